// Pad (replicate, IGEV's InputPadder) and Crop: Middlebury at quarter size padded to 512x768,
// batch 2 with channels not a multiple of 4, one pixel replicated everywhere, no padding.
// Crop takes a window inside the input, and the padded image's window back.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// A copy: equal to the reference on any driver, on random data too.
const Rule kCopy{.tolerance = {0.0, 0.0}};

struct Padding {
  std::string name;
  Shape shape;
  int top, bottom, left, right;
};

const Padding kPaddings[] = {
    {"Middlebury Motorcycle at quarter size to 512x768", {1, 3, 500, 741}, 6, 6, 13, 14},
    {"batch 2, 5 channels, asymmetric", {2, 5, 7, 9}, 0, 3, 2, 0},
    {"one pixel replicated everywhere", {1, 1, 1, 1}, 2, 1, 0, 3},
    {"no padding: a copy", {1, 4, 6, 5}, 0, 0, 0, 0},
};

}  // namespace

std::vector<KernelCase> kernelCasesPad() {
  std::vector<KernelCase> cases;
  for (const Padding& p : kPaddings)
    cases.push_back({.name = p.name,
                     .build =
                         [=](CaseGraph& cg) {
                           cg.output("padded", cg.graph.pad(cg.input("x", p.shape), p.top, p.bottom, p.left, p.right,
                                                            PadMode::Replicate));
                         },
                     .rule = kCopy});
  return cases;
}

std::vector<KernelCase> kernelCasesCrop() {
  std::vector<KernelCase> cases;
  for (const Padding& p : kPaddings)
    cases.push_back({.name = p.name,
                     .build =
                         [=](CaseGraph& cg) {
                           const Shape s = p.shape;
                           const TensorRef x = cg.input("x", s);
                           const TensorRef padded =
                               cg.graph.pad(x, p.top, p.bottom, p.left, p.right, PadMode::Replicate);
                           cg.output("back", cg.graph.crop(padded, p.top, p.left, s.h, s.w));
                           cg.output("inner", cg.graph.crop(x, static_cast<int>(s.h / 3), static_cast<int>(s.w / 4),
                                                            s.h - s.h / 3, (s.w + 1) / 2));
                         },
                     .rule = kCopy});
  return cases;
}

}  // namespace cogstereo::check
