// cogstereo stereo: disparity of the left image from a rectified pair, or from each pair of a
// list or two folders, and what follows from it (KITTI PNG, point cloud, uncertainty, timings).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>

#include "cli/batch_results.hpp"
#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/run_timings.hpp"
#include "cli/shard.hpp"
#include "cli/stereo_model.hpp"
#include "cli/stereo_pairs.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval_shards.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

namespace {

namespace fs = std::filesystem;
using ms = std::chrono::duration<double, std::milli>;

// The camera for --ply: --calib first, then any of --focal/--baseline/--cx/--cy/--doffs on top.
StereoCamera cameraFromArgs(const Args& args) {
  StereoCamera cam;
  if (auto calib = args.get("calib")) cam = readStereoCalib(*calib);
  if (auto f = args.number("focal")) cam.focal = *f;
  if (auto b = args.number("baseline")) cam.baseline = *b;
  if (auto v = args.number("cx")) cam.cx = *v;
  if (auto v = args.number("cy")) cam.cy = *v;
  if (auto v = args.number("doffs")) cam.doffs = *v;
  if (cam.focal == 0.0 && !args.has("focal"))
    throw UsageError{"--ply needs the camera: --focal F --baseline B, or --calib FILE"};
  if (cam.baseline == 0.0 && !args.has("baseline"))
    throw UsageError{"--ply needs the baseline: --baseline B, or --calib FILE"};
  if (!(cam.focal > 0.0)) throw UsageError{"--focal must be positive (pixels), got " + std::to_string(cam.focal)};
  if (!(cam.baseline > 0.0)) throw UsageError{"--baseline must be positive, got " + std::to_string(cam.baseline)};
  return cam;
}

// Where one pair's outputs go; an empty path is not written.
struct OutputPaths {
  std::string pfm, png, kitti, ply, uncertainty, uncertaintyPng;
};

// One pair: each option names its file; the uncertainty's PNG goes beside its PFM.
OutputPaths singleOutputs(const Args& args) {
  OutputPaths to{args.get("out").value_or(""), args.get("png").value_or(""),         args.get("kitti").value_or(""),
                 args.get("ply").value_or(""), args.get("uncertainty").value_or(""), ""};
  if (!to.uncertainty.empty() && !to.png.empty())
    to.uncertaintyPng = fs::path(to.uncertainty).replace_extension(".png").string();
  return to;
}

// A batch: each option names a folder, and the file names differ by option, so that one folder
// may take them all.
OutputPaths batchOutputs(const Args& args, const std::string& name) {
  auto in = [&](const char* option, const std::string& suffix) {
    const auto dir = args.get(option);
    return dir ? (fs::path(*dir) / (name + suffix)).string() : std::string();
  };
  OutputPaths to{in("out", ".pfm"),
                 in("png", ".png"),
                 in("kitti", "_kitti.png"),
                 in("ply", ".ply"),
                 in("uncertainty", "_uncertainty.pfm"),
                 ""};
  if (!to.uncertainty.empty() && !to.png.empty()) to.uncertaintyPng = in("png", "_uncertainty.png");
  return to;
}

// Each file under another name first, renamed when whole: a file that exists is complete.
void writeOutputs(const OutputPaths& to, const StereoResult& out, const Image8& left,
                  const std::optional<StereoCamera>& camera, const std::string& model) {
  auto write = [](const std::string& path, const std::function<void(const std::string&)>& writer) {
    if (!path.empty()) writeAtomically(path, writer);
  };
  write(to.pfm, [&](const std::string& p) { writePfm(p, out.disparity); });
  write(to.png, [&](const std::string& p) { writeColorPng(p, out.disparity, ColourMap::Turbo, "px"); });
  write(to.kitti, [&](const std::string& p) { writeKittiPng(p, out.disparity); });
  write(to.ply, [&](const std::string& p) { writePly(p, out.disparity, left, *camera); });
  if (!to.uncertainty.empty()) {
    if (!out.uncertainty) throw Error(ErrorKind::Unsupported, "the " + model + " model returned no uncertainty");
    write(to.uncertainty, [&](const std::string& p) { writePfm(p, *out.uncertainty); });
    write(to.uncertaintyPng,
          [&](const std::string& p) { writeColorPng(p, *out.uncertainty, ColourMap::Inferno, "log var"); });
  }
}

// Every output of the pair is there already (a rerun of a shard that was killed).
bool outputsExist(const OutputPaths& to) {
  for (const std::string* p : {&to.pfm, &to.png, &to.kitti, &to.ply, &to.uncertainty, &to.uncertaintyPng})
    if (!p->empty() && !fs::exists(*p)) return false;
  return true;
}

struct Pair8 {
  Image8 left, right;
};
Pair8 readPair(const std::string& left, const std::string& right) {
  Pair8 p{readImage8(left), readImage8(right)};
  checkStereoPair(p.left, p.right);  // before the model is compiled for the left image's size
  return p;
}

}  // namespace

int stereoCommand(int argc, char** argv) {
  Args args("stereo",
            "Disparity (full-resolution pixels) of the left image of a rectified stereo pair, or of each pair\n"
            "of a list or of two folders (batch mode: each output option then names a folder).");
  args.option("left", "L", "the left image (PNG, JPEG, BMP, PGM/PPM, PFM; 8 or 16 bit, grey or colour)")
      .option("right", "R", "the right image, the same size as the left")
      .option("list", "FILE", "batch: a file of 'LEFT RIGHT' lines (paths relative to it)")
      .option("left-dir", "DIR", "batch: the left images; each pairs with the same name in --right-dir")
      .option("right-dir", "DIR", "batch: the right images")
      .option("out", "disp.pfm", "write the disparity as PFM (Middlebury); batch: DIR/<name>.pfm")
      .option("png", "disp.png",
              "also write a colour-mapped PNG with its scale (of the uncertainty too, beside its PFM);\n"
              "batch: DIR/<name>.png and DIR/<name>_uncertainty.png")
      .option("kitti", "disp.png",
              "write the disparity as a KITTI 16-bit PNG (d * 256, 0 = invalid); batch: DIR/<name>_kitti.png")
      .option("ply", "cloud.ply", "write a coloured point cloud (binary PLY); needs the camera; batch: DIR/<name>.ply")
      .option("calib", "FILE", "camera from Middlebury calib.txt or KITTI calib_cam_to_cam.txt")
      .option("focal", "F", "focal length in pixels (overrides --calib)")
      .option("baseline", "B", "baseline; the point cloud's unit (overrides --calib)")
      .option("cx", "X", "principal point x in pixels (default: the image centre)")
      .option("cy", "Y", "principal point y in pixels (default: the image centre)")
      .option("doffs", "D", "x difference of the principal points, Middlebury's doffs (default 0)")
      .option("uncertainty", "U.pfm",
              "write the model's uncertainty map as PFM (models that have one); batch: DIR/<name>_uncertainty.pfm")
      .option("json", "timings.json", "one pair: write the timings: load+compile, inference, per stage")
      .option("shard", "I/N",
              "batch: only pair i of the list (sorted folders) where i mod N = I, a cluster job array's task I\n"
              "of N; pairs whose outputs all exist are not run again, so a killed shard reruns alone")
      .option("results", "FILE.json",
              "batch: write what the run did (each pair run or skipped, and its time); with --shard the\n"
              "default is shard-I-of-N.json in the --out folder (or the first output folder given)");
  addStereoModelOptions(args);
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  const StereoModelChoice choice = stereoModelChoice(args);
  const StereoModelKind& kind = choice.kind;
  const int iters = choice.iterations;
  const int modes =
      (args.has("left") || args.has("right")) + args.has("list") + (args.has("left-dir") || args.has("right-dir"));
  if (modes != 1) throw UsageError{"give one of: --left L --right R, --list FILE, or --left-dir L --right-dir R"};
  const bool batch = !args.has("left");
  for (const auto& [a, b] : {std::pair{"left", "right"}, std::pair{"left-dir", "right-dir"}})
    if (args.has(a) != args.has(b)) throw UsageError{std::string("missing --") + (args.has(a) ? b : a)};
  if (!args.has("out") && !args.has("kitti") && !args.has("ply") && !args.has("uncertainty"))
    throw UsageError{"nothing to write: give --out, --kitti, --ply or --uncertainty"};
  if (args.has("uncertainty") && !kind.hasUncertainty)
    throw UsageError{"--uncertainty: the " + kind.name + " model estimates no uncertainty (cogstereo does)"};
  if (batch && args.has("json")) throw UsageError{"--json writes one pair's timings; batch mode takes none"};
  if (!batch && (args.has("shard") || args.has("results")))
    throw UsageError{std::string("--") + (args.has("shard") ? "shard" : "results") +
                     " applies to batch mode (--list, --left-dir)"};
  const Shard shard = args.has("shard") ? parseShard(args.value("shard")) : Shard{};
  const std::optional<StereoCamera> camera = args.has("ply") ? std::optional(cameraFromArgs(args)) : std::nullopt;

  if (!batch) {
    const Pair8 pair = readPair(args.value("left"), args.value("right"));
    Context ctx(contextOptions(args));
    RunTimings timings{
        .device = ctx.device().name, .width = pair.left.width, .height = pair.left.height, .iterations = iters};
    const auto t0 = std::chrono::steady_clock::now();
    auto net = makeStereoModel(choice, ctx);
    net->prepare(pair.left.height, pair.left.width);
    const auto t1 = std::chrono::steady_clock::now();
    StereoResult out;
    {
      ProgressBar bar("stereo");
      StageClock clock;
      out = net->run(pair.left, pair.right, [&](int done, int total) {
        clock.iterationDone(done, timings);
        bar.update(done, total);
      });
      clock.finish(timings);
    }
    const auto t2 = std::chrono::steady_clock::now();
    writeOutputs(singleOutputs(args), out, pair.left, camera, net->name());
    timings.model = net->name();
    timings.loadCompileMs = ms(t1 - t0).count();
    timings.inferenceMs = ms(t2 - t1).count();
    if (auto p = args.get("json")) writeTimingsJson(*p, timings);
    std::fprintf(stderr, "stereo: %s on %s, %dx%d, %d iterations, load+compile %.0f ms, inference %.0f ms\n",
                 timings.model.c_str(), timings.device.c_str(), pair.left.width, pair.left.height, iters,
                 timings.loadCompileMs, timings.inferenceMs);
    return 0;
  }

  const std::vector<StereoPair> pairs = args.has("list")
                                            ? pairsFromList(args.value("list"))
                                            : pairsFromFolders(args.value("left-dir"), args.value("right-dir"));
  for (const char* option : {"out", "png", "kitti", "ply", "uncertainty"})
    if (auto dir = args.get(option)) fs::create_directories(*dir);
  Context ctx(contextOptions(args));
  // Two sizes kept: a list that alternates between two (KITTI's 1242 and 1224 widths) compiles twice.
  auto net = makeStereoModel(choice, ctx, 2);
  double compileMs = 0, inferenceMs = 0;
  std::set<std::pair<int, int>> sizes;
  std::vector<PairDone> done;
  {
    ProgressBar bar("stereo " + std::to_string(pairs.size()) + " pairs");
    for (size_t i = 0; i < pairs.size(); ++i) {
      if (!shard.owns(i)) continue;
      const OutputPaths to = batchOutputs(args, pairs[i].name);
      if (outputsExist(to)) {
        done.push_back({i, pairs[i].name, false, 0.0});
        continue;
      }
      const Pair8 pair = readPair(pairs[i].left, pairs[i].right);
      const auto t0 = std::chrono::steady_clock::now();
      net->prepare(pair.left.height, pair.left.width);
      const auto t1 = std::chrono::steady_clock::now();
      const StereoResult out = net->run(pair.left, pair.right, [](int, int) {});
      const double pairMs = ms(std::chrono::steady_clock::now() - t1).count();
      compileMs += ms(t1 - t0).count();
      inferenceMs += pairMs;
      sizes.insert({pair.left.width, pair.left.height});
      writeOutputs(to, out, pair.left, camera, net->name());
      done.push_back({i, pairs[i].name, true, pairMs});
      bar.update(static_cast<int>(i + 1), static_cast<int>(pairs.size()));
    }
  }
  size_t ran = 0;
  for (const PairDone& d : done) ran += d.ran;
  // A shard always leaves its record: in --results, or beside its outputs.
  std::optional<std::string> resultsPath = args.get("results");
  if (!resultsPath && args.has("shard")) {
    const char* folder = args.has("out")     ? "out"
                         : args.has("kitti") ? "kitti"
                         : args.has("ply")   ? "ply"
                                             : "uncertainty";
    resultsPath = shardSummaryPath(args.value(folder), shard.index, shard.count);
  }
  if (resultsPath) writeBatchResults(*resultsPath, net->name(), ctx.device().name, shard, pairs.size(), done);
  std::string which = std::to_string(done.size()) + " pairs";
  if (args.has("shard")) which += ", shard " + shard.str();
  if (ran < done.size()) which += " (" + std::to_string(done.size() - ran) + " already done)";
  std::fprintf(stderr,
               "stereo: %s on %s, %s of %zu image size(s), %d iterations, load+compile %.0f ms, inference %.0f ms "
               "(%.0f ms a pair)\n",
               net->name().c_str(), ctx.device().name.c_str(), which.c_str(), sizes.size(), iters, compileMs,
               inferenceMs, ran ? inferenceMs / static_cast<double>(ran) : 0.0);
  return 0;
}

}  // namespace cogstereo::cli
