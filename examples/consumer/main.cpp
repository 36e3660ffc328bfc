// Runs a 3x3 box filter as a one-layer graph on the default Vulkan device and checks it: the
// smallest complete use of the runtime's public API (include/cogstereo/cogstereo.hpp).
#include <cmath>
#include <cstdio>

#include "cogstereo/cogstereo.hpp"

int main() {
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
    return 0;
  } catch (const cogstereo::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
