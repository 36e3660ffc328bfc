#include "conformance/expectations.hpp"

#include <fnmatch.h>

#include <cinttypes>
#include <filesystem>
#include <fstream>

#include "cogstereo/error.hpp"

namespace cogstereo::conformance {

namespace {

std::ifstream openOrThrow(const std::string& path, const char* what) {
  std::ifstream f(path);
  if (!f) throw Error(ErrorKind::Io, std::string("cannot read the ") + what + " '" + path + "'");
  return f;
}

bool isComment(const std::string& line) {
  return line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos;
}

std::string lineRef(const std::string& path, int number) { return "'" + path + "' line " + std::to_string(number); }

}  // namespace

std::map<std::string, Status> readBaseline(const std::string& path) {
  std::ifstream f = openOrThrow(path, "baseline");
  std::map<std::string, Status> out;
  std::string line;
  for (int number = 1; std::getline(f, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (isComment(line)) continue;
    const size_t comma = line.find(',');
    const auto status = comma == std::string::npos ? std::nullopt : parseStatus(line.substr(comma + 1));
    if (!status || !isFailure(*status))
      throw Error(ErrorKind::InvalidArgument, lineRef(path, number) + " is '" + line +
                                                  "', expected <case>,<status> with status Fail, Crash or Timeout "
                                                  "(the failures.csv of a run)");
    out[line.substr(0, comma)] = *status;
  }
  return out;
}

std::vector<std::string> readFlakes(const std::string& path) {
  std::ifstream f = openOrThrow(path, "flakes list");
  std::vector<std::string> out;
  std::string line;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!isComment(line)) out.push_back(line);
  }
  return out;
}

HashFile readHashes(const std::string& path) {
  HashFile h;
  if (!std::filesystem::exists(path)) return h;
  std::ifstream f = openOrThrow(path, "hash file");
  std::string line;
  for (int number = 1; std::getline(f, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '#') {
      h.comments.push_back(line);
      continue;
    }
    if (isComment(line)) continue;
    const size_t comma = line.find(',');
    const std::string hex = comma == std::string::npos ? "" : line.substr(comma + 1);
    size_t used = 0;
    uint64_t value = 0;
    try {
      value = std::stoull(hex, &used, 16);
    } catch (const std::exception&) {
      used = 0;
    }
    if (hex.size() != 16 || used != hex.size())
      throw Error(ErrorKind::InvalidArgument,
                  lineRef(path, number) + " is '" + line + "', expected <case>,<16 hex digits>");
    h.hashes[line.substr(0, comma)] = value;
  }
  return h;
}

std::string hashHex(uint64_t hash) {
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, hash);
  return hex;
}

void writeHashes(const std::string& path, const HashFile& file) {
  std::ofstream f(path);
  for (const std::string& c : file.comments) f << c << "\n";
  for (const auto& [name, value] : file.hashes) f << name << "," << hashHex(value) << "\n";
  if (!f) throw Error(ErrorKind::Io, "cannot write the hash file '" + path + "'");
}

bool matchesAny(const std::vector<std::string>& globs, const std::string& name) {
  for (const std::string& g : globs)
    if (fnmatch(g.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

}  // namespace cogstereo::conformance
