// cogstereo stereo: disparity of the left image from a rectified pair with IGEV-Stereo.
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "cli/commands.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

int stereoCommand(int argc, char** argv) {
  Args args("stereo", "Disparity (full-resolution pixels) of the left image of a rectified stereo pair.");
  args.option("model", "NAME", "the network: igev (CogStereo itself comes later)")
      .option("left", "L", "the left image (PNG, JPEG, PPM/PGM, 8 or 16 bit, grey or colour)", true)
      .option("right", "R", "the right image, the same size as the left", true)
      .option("weights", "W.safetensors", "a converted igev file (weights/convert.py)", true)
      .option("out", "disp.pfm", "write the disparity as PFM (Middlebury)", true)
      .option("png", "disp.png", "also write a colour-mapped PNG")
      .option("iters", "N", "GRU iterations (default 32)");
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  const std::string model = args.get("model").value_or("igev");
  if (model != "igev") throw UsageError{"--model must be igev, got '" + model + "'"};
  const int iters = static_cast<int>(args.integer("iters", 32, 1, 1000));

  const Image8 left = readImage8(args.value("left"));
  const Image8 right = readImage8(args.value("right"));
  checkStereoPair(left, right);  // before the model is compiled for the left image's size
  Context ctx(contextOptions(args));
  const auto t0 = std::chrono::steady_clock::now();
  IgevStereo net(ctx, args.value("weights"), left.height, left.width, iters);
  const auto t1 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDERR_FILENO);
  const HostTensor disp = net.run(left, right, [&](int done, int total) {
    if (tty) std::fprintf(stderr, "\rstereo: iteration %d/%d", done, total);
  });
  if (tty) std::fputc('\n', stderr);
  const auto t2 = std::chrono::steady_clock::now();
  writePfm(args.value("out"), disp);
  if (auto png = args.get("png")) writeColorPng(*png, disp);
  using ms = std::chrono::duration<double, std::milli>;
  std::fprintf(stderr, "stereo: %s on %s, %dx%d, %d iterations, load+compile %.0f ms, inference %.0f ms\n",
               net.config().name.c_str(), ctx.device().name.c_str(), left.width, left.height, iters,
               ms(t1 - t0).count(), ms(t2 - t1).count());
  return 0;
}

}  // namespace cogstereo::cli
