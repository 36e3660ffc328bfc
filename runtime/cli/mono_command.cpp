// cogstereo mono: relative inverse depth from one image with Depth-Anything-V2.
#include <chrono>
#include <cstdio>

#include "cli/commands.hpp"
#include "cogstereo/runner.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

int monoCommand(int argc, char** argv) {
  Args args("mono", "Relative inverse depth (larger = nearer) from one image with Depth-Anything-V2 ViT-S/B/L.");
  args.option("image", "IMG", "the input image (PNG, JPEG, BMP, PGM/PPM, PFM; 8 or 16 bit, grey or colour)", true)
      .option("weights", "W.safetensors", "a converted dav2-vits/vitb/vitl file (weights/convert.py)", true)
      .option("out", "depth.pfm", "write the depth map as PFM", true)
      .option("png", "depth.png", "also write a colour-mapped PNG with its scale")
      .option("input-size", "N", "short side of the network input, a multiple of 14 (default 518)");
  addDeviceOptions(args);
  addPrecisionOption(args);
  if (!args.parse(argc, argv, 2)) return 0;
  RunnerOptions options;
  options.precision = precisionOption(args);
  options.fp16Arithmetic = fp16ArithmeticOption(args);
  const long long inputSize = args.integer("input-size", 518, 14, 8190);
  if (inputSize % 14)
    throw UsageError{"--input-size must be a multiple of 14 (the patch size), got " + std::to_string(inputSize)};

  const Image8 image = readImage8(args.value("image"));
  Context ctx(contextOptions(args));
  const auto t0 = std::chrono::steady_clock::now();
  options.dav2InputSize = inputSize;
  MonoRunner model(ctx, args.value("weights"), options);
  model.prepare(image.height, image.width);
  const auto t1 = std::chrono::steady_clock::now();
  const HostTensor depth = model.run(image);
  const auto t2 = std::chrono::steady_clock::now();
  writePfm(args.value("out"), depth);
  if (auto png = args.get("png")) writeColorPng(*png, depth, ColourMap::Turbo, "inv depth");
  using ms = std::chrono::duration<double, std::milli>;
  std::fprintf(stderr, "mono: %s on %s, %dx%d, load+compile %.0f ms, inference %.0f ms\n", model.name().c_str(),
               ctx.device().name.c_str(), image.width, image.height, ms(t1 - t0).count(), ms(t2 - t1).count());
  return 0;
}

}  // namespace cogstereo::cli
