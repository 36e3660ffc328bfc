// Concat along channels, images and volumes: channel counts that are not multiples of 4 shift
// the later inputs' lanes across texels; more inputs than the kernel binds become a chain.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// A copy: equal to the reference on any driver, on random data too.
const Rule kCopy{.tolerance = {0.0, 0.0}};

KernelCase concatCase(std::string name, std::vector<int64_t> channels, int64_t n, int64_t h, int64_t w,
                      int64_t depth = 1) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                std::vector<TensorRef> inputs;
                for (size_t k = 0; k < channels.size(); ++k)
                  inputs.push_back(
                      cg.input("x" + std::to_string(k), {.n = n, .c = channels[k], .h = h, .w = w, .d = depth}));
                cg.output("y", cg.graph.concat(inputs));
              },
          .rule = kCopy};
}

}  // namespace

std::vector<KernelCase> kernelCasesConcat() {
  return {
      concatCase("96+96, texel-aligned (IGEV neck)", {96, 96}, 1, 12, 16),
      concatCase("127+1 (motion encoder: cat[conv, disp])", {127, 1}, 2, 5, 7),
      concatCase("1+1: two lanes of one texel from two inputs", {1, 1}, 1, 3, 3),
      concatCase("3+5+2: every boundary unaligned", {3, 5, 2}, 2, 4, 6),
      concatCase("128+128+128 (GRU inputs)", {128, 128, 128}, 1, 3, 4),
      concatCase("2+4+1+7, 1 pixel high", {2, 4, 1, 7}, 1, 1, 9),
      concatCase("1+2+...+7: more inputs than the kernel binds, a chain", {1, 2, 3, 4, 5, 6, 7}, 2, 2, 3),
      concatCase("a single input is a copy", {6}, 1, 2, 2),
      concatCase("volumes 32+32 (hourglass)", {32, 32}, 1, 3, 4, 6),
      concatCase("volumes 3+6, batch 2", {3, 6}, 2, 2, 3, 5),
  };
}

}  // namespace cogstereo::check
