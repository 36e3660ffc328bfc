// cogstereo stereo: disparity of the left image from a rectified pair, and what follows from it
// (KITTI PNG, point cloud, uncertainty, timings).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/run_timings.hpp"
#include "cli/stereo_model.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

namespace {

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

}  // namespace

int stereoCommand(int argc, char** argv) {
  Args args("stereo", "Disparity (full-resolution pixels) of the left image of a rectified stereo pair.");
  args.option("left", "L", "the left image (PNG, JPEG, BMP, PGM/PPM, PFM; 8 or 16 bit, grey or colour)", true)
      .option("right", "R", "the right image, the same size as the left", true)
      .option("out", "disp.pfm", "write the disparity as PFM (Middlebury)")
      .option("png", "disp.png", "also write a colour-mapped PNG (of the uncertainty too, beside its PFM)")
      .option("kitti", "disp.png", "write the disparity as a KITTI 16-bit PNG (d * 256, 0 = invalid)")
      .option("ply", "cloud.ply", "write a coloured point cloud (binary PLY); needs the camera")
      .option("calib", "FILE", "camera from Middlebury calib.txt or KITTI calib_cam_to_cam.txt")
      .option("focal", "F", "focal length in pixels (overrides --calib)")
      .option("baseline", "B", "baseline; the point cloud's unit (overrides --calib)")
      .option("cx", "X", "principal point x in pixels (default: the image centre)")
      .option("cy", "Y", "principal point y in pixels (default: the image centre)")
      .option("doffs", "D", "x difference of the principal points, Middlebury's doffs (default 0)")
      .option("uncertainty", "U.pfm", "write the model's uncertainty map as PFM (models that have one)")
      .option("json", "timings.json", "write the timings: load+compile, inference, per stage");
  addStereoModelOptions(args);
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  const StereoModelChoice choice = stereoModelChoice(args);
  const StereoModelKind& kind = choice.kind;
  const int iters = choice.iterations;
  if (!args.has("out") && !args.has("kitti") && !args.has("ply") && !args.has("uncertainty"))
    throw UsageError{"nothing to write: give --out, --kitti, --ply or --uncertainty"};
  if (args.has("uncertainty") && !kind.hasUncertainty)
    throw UsageError{"--uncertainty: the " + kind.name + " model estimates no uncertainty (cogstereo does)"};
  const std::optional<StereoCamera> camera = args.has("ply") ? std::optional(cameraFromArgs(args)) : std::nullopt;

  const Image8 left = readImage8(args.value("left"));
  const Image8 right = readImage8(args.value("right"));
  checkStereoPair(left, right);  // before the model is compiled for the left image's size
  Context ctx(contextOptions(args));
  RunTimings timings{.device = ctx.device().name, .width = left.width, .height = left.height, .iterations = iters};
  const auto t0 = std::chrono::steady_clock::now();
  auto net = makeStereoModel(choice, ctx);
  net->prepare(left.height, left.width);
  const auto t1 = std::chrono::steady_clock::now();
  StereoResult out;
  {
    ProgressBar bar("stereo");
    StageClock clock;
    out = net->run(left, right, [&](int done, int total) {
      clock.iterationDone(done, timings);
      bar.update(done, total);
    });
    clock.finish(timings);
  }
  const auto t2 = std::chrono::steady_clock::now();
  if (auto p = args.get("out")) writePfm(*p, out.disparity);
  if (auto p = args.get("png")) writeColorPng(*p, out.disparity);
  if (auto p = args.get("kitti")) writeKittiPng(*p, out.disparity);
  if (auto p = args.get("ply")) writePly(*p, out.disparity, left, *camera);
  if (auto p = args.get("uncertainty")) {
    if (!out.uncertainty) throw Error(ErrorKind::Unsupported, "the " + net->name() + " model returned no uncertainty");
    writePfm(*p, *out.uncertainty);
    if (args.has("png")) writeColorPng(std::filesystem::path(*p).replace_extension(".png").string(), *out.uncertainty);
  }
  using ms = std::chrono::duration<double, std::milli>;
  timings.model = net->name();
  timings.loadCompileMs = ms(t1 - t0).count();
  timings.inferenceMs = ms(t2 - t1).count();
  if (auto p = args.get("json")) writeTimingsJson(*p, timings);
  std::fprintf(stderr, "stereo: %s on %s, %dx%d, %d iterations, load+compile %.0f ms, inference %.0f ms\n",
               timings.model.c_str(), timings.device.c_str(), left.width, left.height, iters, timings.loadCompileMs,
               timings.inferenceMs);
  return 0;
}

}  // namespace cogstereo::cli
