// Where each benchmark keeps its stereo pairs and ground truth.
#include <algorithm>
#include <filesystem>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"

namespace cogstereo {

namespace fs = std::filesystem;

namespace {

Error missing(const fs::path& p, const std::string& what) {
  return Error(ErrorKind::Io, "missing " + what + " '" + p.string() + "'");
}

std::string required(const fs::path& p, const std::string& what) {
  if (!fs::is_regular_file(p)) throw missing(p, what);
  return p.string();
}

std::string optionalFile(const fs::path& p) { return fs::is_regular_file(p) ? p.string() : std::string(); }

std::vector<fs::path> sortedDirs(const fs::path& root) {
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

// MiddEval3 as downloaded holds trainingF/H/Q beside test*: accept one of them as the root.
fs::path middleburySplit(const fs::path& root) {
  if (fs::is_regular_file(root / "im0.png"))
    throw Error(ErrorKind::InvalidArgument,
                "'" + root.string() + "' is one scene; --root takes the directory that holds the scenes");
  std::vector<fs::path> splits;
  for (const char* s : {"trainingF", "trainingH", "trainingQ"})
    if (fs::is_directory(root / s)) splits.push_back(root / s);
  if (splits.size() > 1)
    throw Error(ErrorKind::InvalidArgument, "'" + root.string() + "' holds several splits (" +
                                                splits[0].filename().string() + ", " + splits[1].filename().string() +
                                                ", ...); give one of them as --root");
  return splits.empty() ? root : splits[0];
}

// Middlebury and ETH3D: one directory per scene, im0/im1/disp0GT.pfm/mask0nocc.png.
std::vector<EvalScene> perSceneDirs(const fs::path& root, const fs::path& gtRoot) {
  std::vector<EvalScene> scenes;
  for (const fs::path& dir : sortedDirs(root)) {
    if (!fs::is_regular_file(dir / "im0.png")) continue;  // not a scene (e.g. a README folder)
    const std::string name = dir.filename().string();
    fs::path gtDir = dir;
    if (!fs::is_regular_file(dir / "disp0GT.pfm") && fs::is_regular_file(gtRoot / name / "disp0GT.pfm"))
      gtDir = gtRoot / name;
    scenes.push_back({name, required(dir / "im0.png", "left image"), required(dir / "im1.png", "right image"),
                      required(gtDir / "disp0GT.pfm", "ground truth"), optionalFile(gtDir / "mask0nocc.png"), ""});
  }
  return scenes;
}

// KITTI: frames NNNNNN_10.png in parallel directories.
std::vector<EvalScene> kittiFrames(const fs::path& root, const char* leftDir, const char* rightDir, const char* allDir,
                                   const char* nocDir) {
  if (!fs::is_directory(root / leftDir)) throw missing(root / leftDir, "directory");
  std::vector<std::string> frames;
  for (const auto& e : fs::directory_iterator(root / leftDir)) {
    const std::string f = e.path().filename().string();
    if (f.size() > 7 && f.compare(f.size() - 7, 7, "_10.png") == 0) frames.push_back(f);
  }
  std::sort(frames.begin(), frames.end());
  std::vector<EvalScene> scenes;
  for (const std::string& f : frames)
    scenes.push_back({f.substr(0, f.size() - 7), (root / leftDir / f).string(),
                      required(root / rightDir / f, "right image"), required(root / allDir / f, "ground truth"), "",
                      optionalFile(root / nocDir / f)});
  return scenes;
}

}  // namespace

Benchmark parseBenchmark(const std::string& name) {
  for (Benchmark b : {Benchmark::Middlebury, Benchmark::Kitti2012, Benchmark::Kitti2015, Benchmark::Eth3d})
    if (benchmarkName(b) == name) return b;
  throw Error(ErrorKind::InvalidArgument, "unknown dataset '" + name + "' (middlebury, kitti2012, kitti2015, eth3d)");
}

std::string benchmarkName(Benchmark benchmark) {
  switch (benchmark) {
    case Benchmark::Middlebury:
      return "middlebury";
    case Benchmark::Kitti2012:
      return "kitti2012";
    case Benchmark::Kitti2015:
      return "kitti2015";
    case Benchmark::Eth3d:
      return "eth3d";
  }
  return "?";
}

std::vector<EvalScene> findScenes(Benchmark benchmark, const std::string& rootPath) {
  fs::path root(rootPath);
  if (!root.has_filename()) root = root.parent_path();  // "dir/": root_gt must be a sibling, not a child
  if (!fs::is_directory(root)) throw Error(ErrorKind::Io, "dataset root '" + rootPath + "' is not a directory");
  std::vector<EvalScene> scenes;
  switch (benchmark) {
    case Benchmark::Middlebury:
      scenes = perSceneDirs(middleburySplit(root), root);
      break;
    case Benchmark::Eth3d:
      scenes = perSceneDirs(root, root.string() + "_gt");
      break;
    case Benchmark::Kitti2012:
      scenes = kittiFrames(root, "colored_0", "colored_1", "disp_occ", "disp_noc");
      break;
    case Benchmark::Kitti2015:
      scenes = kittiFrames(root, "image_2", "image_3", "disp_occ_0", "disp_noc_0");
      break;
  }
  if (scenes.empty())
    throw Error(ErrorKind::InvalidArgument, "no " + benchmarkName(benchmark) + " scenes under '" + rootPath + "' (" +
                                                (benchmark == Benchmark::Kitti2012 ? "expected colored_0/NNNNNN_10.png"
                                                 : benchmark == Benchmark::Kitti2015 ? "expected image_2/NNNNNN_10.png"
                                                                                     : "expected <scene>/im0.png") +
                                                ")");
  return scenes;
}

}  // namespace cogstereo
