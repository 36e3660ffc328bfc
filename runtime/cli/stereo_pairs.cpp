#include "cli/stereo_pairs.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cogstereo/error.hpp"

namespace cogstereo::cli {

namespace fs = std::filesystem;

namespace {

bool isImage(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".pfm"})
    if (ext == e) return true;
  return false;
}

// The deepest folder every path lies in.
fs::path commonFolder(const std::vector<fs::path>& paths) {
  fs::path common = paths.front().parent_path();
  for (const fs::path& p : paths) {
    const fs::path folder = p.parent_path();
    fs::path shared;
    auto a = common.begin(), b = folder.begin();
    for (; a != common.end() && b != folder.end() && *a == *b; ++a, ++b) shared /= *a;
    common = shared;
  }
  return common;
}

void checkUniqueNames(const std::vector<StereoPair>& pairs, const std::string& source) {
  std::map<std::string, const StereoPair*> seen;
  for (const StereoPair& p : pairs) {
    auto [it, added] = seen.emplace(p.name, &p);
    if (!added)
      throw Error(ErrorKind::InvalidArgument, source + ": '" + it->second->left + "' and '" + p.left +
                                                  "' would both write outputs named '" + p.name + "'");
  }
}

}  // namespace

std::vector<StereoPair> pairsFromList(const std::string& listPath) {
  std::ifstream in(listPath);
  if (!in || fs::is_directory(listPath)) throw Error(ErrorKind::Io, "cannot read the pair list '" + listPath + "'");
  const fs::path base = fs::path(listPath).parent_path();
  std::vector<StereoPair> pairs;
  std::vector<fs::path> lefts;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::string left, right, extra;
    if (!(words >> left) || left[0] == '#') continue;
    if (!(words >> right) || (words >> extra))
      throw Error(ErrorKind::InvalidArgument, "pair list '" + listPath + "' line " + std::to_string(number) +
                                                  ": expected 'LEFT RIGHT', got '" + line + "'");
    auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : base / p; };
    lefts.push_back(resolve(left).lexically_normal());
    pairs.push_back({resolve(left).string(), resolve(right).string(), ""});
  }
  if (pairs.empty()) throw Error(ErrorKind::InvalidArgument, "pair list '" + listPath + "' holds no pairs");
  const fs::path common = commonFolder(lefts);
  for (size_t i = 0; i < pairs.size(); ++i) {
    std::string name = lefts[i].lexically_relative(common).replace_extension().string();
    std::replace(name.begin(), name.end(), '/', '_');
    pairs[i].name = name;
  }
  checkUniqueNames(pairs, "pair list '" + listPath + "'");
  return pairs;
}

std::vector<StereoPair> pairsFromFolders(const std::string& leftDir, const std::string& rightDir) {
  for (const std::string& dir : {leftDir, rightDir})
    if (!fs::is_directory(dir)) throw Error(ErrorKind::Io, "no folder '" + dir + "'");
  std::vector<fs::path> lefts;
  for (const fs::directory_entry& e : fs::directory_iterator(leftDir))
    if (e.is_regular_file() && isImage(e.path())) lefts.push_back(e.path());
  if (lefts.empty()) throw Error(ErrorKind::InvalidArgument, "no images in '" + leftDir + "'");
  std::sort(lefts.begin(), lefts.end());
  std::vector<StereoPair> pairs;
  for (const fs::path& left : lefts) {
    const fs::path right = fs::path(rightDir) / left.filename();
    if (!fs::exists(right))
      throw Error(ErrorKind::Io, "'" + left.string() + "' has no right image: no '" + right.string() + "'");
    pairs.push_back({left.string(), right.string(), left.stem().string()});
  }
  checkUniqueNames(pairs, "'" + leftDir + "'");  // a.png and a.jpg
  return pairs;
}

}  // namespace cogstereo::cli
