// cogstereo demo: CogStereo on the Middlebury 2014 Motorcycle pair the set-up lays out
// (weights/tools/sample_motorcycle.py), its disparity as a colour PNG and its errors against
// the pair's ground truth. It runs the bundled weights; until trained ones ship
// (weights/bundled/), a seeded, untrained CogStereo-tiny, and it says so.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

namespace {

constexpr uint64_t kSeededDemoSeed = 7;

// A seeded cogstereo-tiny file in the temporary directory, removed with this object.
struct SeededWeights {
  std::string path;
  SeededWeights() {
    const CogStereoConfig cfg = CogStereoConfig::builtin("cogstereo-tiny");
    path = (std::filesystem::temp_directory_path() / ("cogstereo_demo_" + std::to_string(::getpid()) + ".safetensors"))
               .string();
    writeSeededWeights(path, kSeededDemoSeed, cfg.expectedWeights(),
                       {{"family", "cogstereo"}, {"model", cfg.name}, {"config", cfg.toJson()}});
  }
  ~SeededWeights() { std::filesystem::remove(path); }
};

}  // namespace

int demoCommand(int argc, char** argv) {
  Args args("demo", "CogStereo on the bundled Middlebury Motorcycle pair: the disparity PNG and its errors.");
  args.option("sample", "DIR", "a Middlebury scene: im0.png, im1.png, disp0GT.pfm (default: the one the set-up made)")
      .option("weights", "W.safetensors", "a converted cogstereo file (default: the bundled weights)")
      .option("out", "disp.png", "where the colour-mapped disparity goes (default demo_disparity.png)")
      .option("iters", "N", "GRU iterations (default 32)");
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  const int iters = static_cast<int>(args.integer("iters", 32, 1, 1000));
  const std::filesystem::path sample = args.get("sample").value_or(COGSTEREO_SAMPLE_DIR);
  for (const char* file : {"im0.png", "im1.png", "disp0GT.pfm"})
    if (!std::filesystem::exists(sample / file))
      throw Error(ErrorKind::Io, "sample pair: no '" + (sample / file).string() +
                                     "'; scripts/demo.sh lays it out with weights/tools/sample_motorcycle.py");

  std::optional<SeededWeights> seeded;
  std::string weights;
  if (auto w = args.get("weights")) {
    weights = *w;
  } else if (std::filesystem::exists(COGSTEREO_BUNDLED_WEIGHTS)) {
    weights = COGSTEREO_BUNDLED_WEIGHTS;
  } else {
    std::printf(
        "demo: no trained CogStereo weights are bundled yet (weights/bundled/ holds none), so this runs\n"
        "      CogStereo-tiny with SEEDED, UNTRAINED weights: the pipeline is real, the disparity is not\n"
        "      a result and its errors below mean nothing about the method.\n");
    seeded.emplace();
    weights = seeded->path;
  }

  const Image8 left = readImage8((sample / "im0.png").string()), right = readImage8((sample / "im1.png").string());
  checkStereoPair(left, right);
  const HostTensor gt = readGroundTruth((sample / "disp0GT.pfm").string());
  if (gt.shape.h != left.height || gt.shape.w != left.width)
    throw Error(ErrorKind::InvalidArgument, "ground truth is " + gt.shape.str() + " but the images are " +
                                                std::to_string(left.width) + "x" + std::to_string(left.height));
  Context ctx(contextOptions(args));
  const auto t0 = std::chrono::steady_clock::now();
  CogStereo net(ctx, weights, left.height, left.width, iters);
  const auto t1 = std::chrono::steady_clock::now();
  CogStereo::Result result;
  {
    ProgressBar bar("demo");
    result = net.run(left, right, [&](int done, int total) { bar.update(done, total); });
  }
  const auto t2 = std::chrono::steady_clock::now();
  const std::string out = args.get("out").value_or("demo_disparity.png");
  writeColorPng(out, result.disparity);

  using ms = std::chrono::duration<double, std::milli>;
  EvalRun run{"middlebury", net.config().name, ctx.device().name, iters, {}};
  run.rows.push_back({sample.filename().string(), left.width, left.height, evaluateScene(result.disparity, gt, {}),
                      ms(t2 - t1).count()});
  std::printf("demo: %s on %s, %dx%d, %d iterations: load+compile %.0f ms, inference %.0f ms\n",
              net.config().name.c_str(), ctx.device().name.c_str(), left.width, left.height, iters, ms(t1 - t0).count(),
              ms(t2 - t1).count());
  std::printf("demo: disparity written to %s\n%s", out.c_str(), formatEvalTable(run).c_str());
  if (seeded) std::printf("demo: (untrained weights: see above)\n");
  return 0;
}

}  // namespace cogstereo::cli
