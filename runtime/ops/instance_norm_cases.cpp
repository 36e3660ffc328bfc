// InstanceNorm2d (affine=False) against the double-precision statistics of the reference: IGEV's
// 120x160 planes, channel counts with padding lanes, batch 2, large means where a one-pass fp32
// variance would cancel, the fused activations, and a variance comparable to eps.
#include <string>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// Normalising divides by a square root: within the tolerance, on random data only (the ranges
// are the point of the cases).
KernelCase normCase(std::string name, Shape x, float lo, float hi, ActivationSpec act = {}) {
  return {.name = std::move(name),
          .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.instanceNorm(cg.input("x", x, lo, hi), 1e-5f, act)); },
          .rule = {.tolerance = {1e-5, 1e-5}, .exactEqual = false, .equalWithoutFma = false},
          .fills = {Fill::Random}};
}

}  // namespace

std::vector<KernelCase> kernelCasesInstanceNorm() {
  const ActivationSpec leaky{Activation::LeakyReLU, 0.01f};
  return {
      normCase("IGEV conv4, 48 ch at 120x160, LeakyReLU", {1, 48, 120, 160}, -2.0f, 2.0f, leaky),
      normCase("stem, 3 ch, batch 2, ReLU", {2, 3, 37, 41}, -1.0f, 1.0f, {Activation::ReLU}),
      normCase("5 ch, 2x1 plane", {1, 5, 2, 1}, -1.0f, 1.0f),
      normCase("mean 100, 6 ch, 120x160", {1, 6, 120, 160}, 99.0f, 101.0f),
      normCase("mean -3000, 7 ch, batch 2", {2, 7, 33, 65}, -3001.0f, -2999.0f, leaky),
      normCase("1 ch, 1x19 plane, sigmoid", {1, 1, 1, 19}, -3.0f, 3.0f, {Activation::Sigmoid}),
      // The result depends on eps through the reference's formula.
      normCase("variance comparable to eps", {1, 4, 3, 5}, -3e-3f, 3e-3f),
  };
}

}  // namespace cogstereo::check
