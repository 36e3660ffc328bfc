// Reshape (an image to tokens and back) and DepthToChannels (a one-channel volume's depth read
// as channels, 5 of them leaving padding lanes): copies.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// A copy: equal to the reference on any driver, on random data too.
const Rule kCopy{.tolerance = {0.0, 0.0}};

}  // namespace

std::vector<KernelCase> kernelCasesReshape() {
  return {{.name = "image 2x6x5x7 to tokens 2x6x1x35 and back",
           .build =
               [](CaseGraph& cg) {
                 const Shape image{2, 6, 5, 7};
                 const TensorRef tokens = cg.graph.reshape(cg.input("x", image), {2, 6, 1, 35}, "to_tokens");
                 cg.output("tokens", tokens);
                 cg.output("back", cg.graph.reshape(tokens, image, "to_image"));
               },
           .rule = kCopy}};
}

std::vector<KernelCase> kernelCasesDepthToChannels() {
  std::vector<KernelCase> cases;
  for (const int64_t depth : {5, 48})
    cases.push_back({.name = "2x1x" + std::to_string(depth) + "x3x4",
                     .build =
                         [=](CaseGraph& cg) {
                           const TensorRef x = cg.input("x", {.n = 2, .c = 1, .h = 3, .w = 4, .d = depth});
                           cg.output("y", cg.graph.depthToChannels(x, "logits"));
                         },
                     .rule = kCopy});
  return cases;
}

}  // namespace cogstereo::check
