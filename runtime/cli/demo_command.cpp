// cogstereo demo: CogStereo on the Middlebury 2014 Motorcycle pair the set-up lays out
// (weights/tools/sample_motorcycle.py): one panel PNG (the left image, the disparity, its errors
// against the pair's ground truth and the uncertainty) and the errors as a table, beside those
// of OpenCV's StereoSGBM. It runs the bundled weights
// (weights/bundled/cogstereo-demo.safetensors, trained by weights/train/demo_recipe.sh).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/runner.hpp"

namespace cogstereo::cli {

int demoCommand(int argc, char** argv) {
  Args args("demo",
            "CogStereo on the bundled Middlebury Motorcycle pair: a panel PNG of the disparity, its errors\n"
            "and its uncertainty, and the errors beside those of OpenCV's StereoSGBM.");
  args.option("sample", "DIR", "a Middlebury scene: im0.png, im1.png, disp0GT.pfm (default: the one the set-up made)")
      .option("weights", "W.safetensors", "a converted stereo network's file (default: the bundled weights)")
      .option("out", "panel.png", "where the panel goes (default demo_panel.png)")
      .option("iters", "N", "GRU iterations (default 32)");
  addDeviceOptions(args);
  addPrecisionOption(args);
  if (!args.parse(argc, argv, 2)) return 0;
  const int iters = static_cast<int>(args.integer("iters", 32, 1, 1000));
  const std::filesystem::path sample = args.get("sample").value_or(COGSTEREO_SAMPLE_DIR);
  for (const char* file : {"im0.png", "im1.png", "disp0GT.pfm"})
    if (!std::filesystem::exists(sample / file))
      throw Error(ErrorKind::Io, "sample pair: no '" + (sample / file).string() +
                                     "'; scripts/demo.sh lays it out with weights/tools/sample_motorcycle.py");

  const std::string weights = args.get("weights").value_or(COGSTEREO_BUNDLED_WEIGHTS);
  if (!args.has("weights") && !std::filesystem::exists(weights))
    throw Error(ErrorKind::Io, "no bundled weights '" + weights +
                                   "': bash weights/train/demo_recipe.sh trains them "
                                   "(weights/bundled/README.md), or give --weights");

  const Image8 left = readImage8((sample / "im0.png").string()), right = readImage8((sample / "im1.png").string());
  checkStereoPair(left, right);
  const HostTensor gt = readGroundTruth((sample / "disp0GT.pfm").string());
  if (gt.shape.h != left.height || gt.shape.w != left.width)
    throw Error(ErrorKind::InvalidArgument, "ground truth is " + gt.shape.str() + " but the images are " +
                                                std::to_string(left.width) + "x" + std::to_string(left.height));
  Context ctx(contextOptions(args));
  const auto t0 = std::chrono::steady_clock::now();
  RunnerOptions options;
  options.iterations = iters;
  options.precision = precisionOption(args);
  options.fp16Arithmetic = fp16ArithmeticOption(args);
  StereoRunner net(ctx, weights, options);
  net.prepare(left.height, left.width);
  const auto t1 = std::chrono::steady_clock::now();
  StereoResult result;
  {
    ProgressBar bar("demo");
    result = net.run(left, right, [&](int done, int total) { bar.update(done, total); });
  }
  const auto t2 = std::chrono::steady_clock::now();
  const std::string out = args.get("out").value_or("demo_panel.png");
  writeStereoPanel(out,
                   {left, result.disparity, gt, result.uncertainty,
                    net.name() + " on " + sample.filename().string() + ", " + std::to_string(iters) + " iterations"});

  using ms = std::chrono::duration<double, std::milli>;
  EvalRun run{"middlebury", net.name(), ctx.device().name, iters, {}};
  run.rows.push_back({sample.filename().string(), left.width, left.height, evaluateScene(result.disparity, gt, {}),
                      ms(t2 - t1).count()});
  std::printf("demo: %s on %s, %dx%d, %d iterations: load+compile %.0f ms, inference %.0f ms\n", net.name().c_str(),
              ctx.device().name.c_str(), left.width, left.height, iters, ms(t1 - t0).count(), ms(t2 - t1).count());
  std::printf("demo: panel written to %s\n%s", out.c_str(), formatEvalTable(run).c_str());

  const auto t3 = std::chrono::steady_clock::now();
  const HostTensor sgbm = sgbmDisparity(left, right);  // 64 disparities: Motorcycle's reach 60 px (design.md §6)
  EvalRun baseline{"middlebury", "sgbm", "CPU", 0, {}};
  baseline.rows.push_back({sample.filename().string(), left.width, left.height, evaluateScene(sgbm, gt, {}),
                           ms(std::chrono::steady_clock::now() - t3).count()});
  std::printf("demo: beside it, OpenCV's StereoSGBM (the classical baseline, `eval --model sgbm`):\n%s",
              formatEvalTable(baseline).c_str());
  return 0;
}

}  // namespace cogstereo::cli
