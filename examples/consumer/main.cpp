// Uses an installed runtime (include/cogstereo/cogstereo.hpp) two ways and checks each:
//   consumer            a 3x3 box filter as a one-layer graph on the default Vulkan device;
//   consumer W.safetensors   also the stereo network those weights hold, through StereoRunner,
//                       on a synthetic pair whose right image is the left shifted by 4 pixels.
#include <cmath>
#include <cstdio>

#include "cogstereo/cogstereo.hpp"

namespace {

int runStereo(const char* weights) {
  cogstereo::RunnerOptions options;
  options.iterations = 1;
  cogstereo::StereoRunner stereo(weights, options);
  const int h = 64, w = 96, shift = 4;
  cogstereo::Image8 left{h, w, std::vector<unsigned char>(size_t(h) * w * 3)}, right = left;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        auto texture = [&](int u) { return static_cast<unsigned char>((u * 7919 + y * 104729 + c * 31) % 251); };
        left.bgr[(size_t(y) * w + x) * 3 + c] = texture(x);
        right.bgr[(size_t(y) * w + x) * 3 + c] = texture(x + shift);
      }
  const cogstereo::StereoResult r = stereo.run(left, right);
  for (float d : r.disparity.data)
    if (!std::isfinite(d)) {
      std::fprintf(stderr, "consumer: %s gave a non-finite disparity\n", stereo.name().c_str());
      return 1;
    }
  std::printf("consumer: %s ran on a %dx%d pair: disparity %lldx%lld%s\n", stereo.name().c_str(), w, h,
              static_cast<long long>(r.disparity.shape.w), static_cast<long long>(r.disparity.shape.h),
              r.uncertainty ? ", with its uncertainty" : "");
  return r.disparity.shape.h == h && r.disparity.shape.w == w ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    cogstereo::Context context;
    cogstereo::Graph graph;
    const cogstereo::Shape shape{1, 1, 8, 8};
    const auto image = graph.input("image", shape);
    const auto ones = graph.constant("box", cogstereo::HostTensor({1, 1, 3, 3}, 1.0f));
    graph.output("blurred", graph.conv2d(image, ones, std::nullopt, {.padH = 1, .padW = 1}, {}, "box"));
    cogstereo::Executor executor(context, graph);

    cogstereo::HostTensor ramp(shape);
    for (size_t i = 0; i < ramp.data.size(); ++i) ramp.data[i] = static_cast<float>(i % 8);
    const cogstereo::HostTensor out = executor.run({{"image", ramp}}).at("blurred");
    // Inside the image, each output sums 3 rows of x - 1, x, x + 1: 9 x.
    for (int64_t y = 1; y < 7; ++y)
      for (int64_t x = 1; x < 7; ++x)
        if (std::fabs(out.at(0, 0, y, x) - 9.0f * static_cast<float>(x)) > 1e-5f) {
          std::fprintf(stderr, "consumer: output (%lld, %lld) is %g, expected %g\n", static_cast<long long>(y),
                       static_cast<long long>(x), out.at(0, 0, y, x), 9.0 * static_cast<double>(x));
          return 1;
        }
    std::printf("consumer: a 3x3 box filter ran on %s and gave the expected sums\n", context.device().name.c_str());
    return argc > 1 ? runStereo(argv[1]) : 0;
  } catch (const cogstereo::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
