// Resize, bilinear (align_corners=True) and nearest: DAv2's sizes, arbitrary ratios,
// downsampling, 1-pixel edges, and for nearest x4 (IGEV context_upsample) and 14 -> 46, where
// PyTorch's fp32 index differs from the exact floor(dst * in / out).
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

struct Size {
  std::string name;
  Shape x;
  int64_t outH, outW;
};

const Size kSizes[] = {
    {"x2, DAv2 refinenet1", {1, 8, 37, 49}, 74, 98},
    {"x4", {1, 5, 19, 25}, 76, 100},
    {"19x25 -> 37x49, DAv2 refinenet4", {1, 6, 19, 25}, 37, 49},
    {"296x392 -> 518x686, DAv2 head", {1, 4, 296, 392}, 518, 686},
    {"one channel (PyTorch's channels-last kernel)", {1, 1, 74, 98}, 120, 160},
    {"downsample 40x50 -> 21x25, batch 2", {2, 3, 40, 50}, 21, 25},
    {"same size", {1, 4, 9, 9}, 9, 9},
    {"1x1 -> 5x7", {1, 3, 1, 1}, 5, 7},
    {"5x7 -> 1x1", {1, 3, 5, 7}, 1, 1},
    {"1x9 -> 3x1", {1, 2, 1, 9}, 3, 1},
    {"6x1 -> 1x4", {1, 2, 6, 1}, 1, 4},
};

// Bilinear agrees to about an ulp: the kernel writes PyTorch's fma() blend, which a driver may
// round twice. Outputs of random data lie within [-1, 1]; a few ulp of 1 bounds the rounding
// of three blends. Exact data would not stay exact through the blend weights.
const Rule kBilinear{.tolerance = {3e-7, 0.0}, .exactEqual = false, .equalWithoutFma = false};
// Nearest is a copy: equal to the reference on any driver, on random data too.
const Rule kNearest{.tolerance = {0.0, 0.0}};

KernelCase resizeCase(const std::string& name, Shape x, int64_t outH, int64_t outW, ResizeMode mode) {
  const bool bilinear = mode == ResizeMode::BilinearAlignCorners;
  KernelCase kc{.name = (bilinear ? "bilinear " : "nearest ") + name,
                .build = [=](CaseGraph& cg) { cg.output("y", cg.graph.resize(cg.input("x", x), outH, outW, mode)); },
                .rule = bilinear ? kBilinear : kNearest};
  if (bilinear) kc.fills = {Fill::Random};
  return kc;
}

}  // namespace

std::vector<KernelCase> kernelCasesResize() {
  std::vector<KernelCase> cases;
  for (const ResizeMode mode : {ResizeMode::BilinearAlignCorners, ResizeMode::Nearest})
    for (const Size& s : kSizes) cases.push_back(resizeCase(s.name, s.x, s.outH, s.outW, mode));
  cases.push_back(resizeCase("x4 12 -> 48 (IGEV context_upsample)", {1, 4, 12, 12}, 48, 48, ResizeMode::Nearest));
  cases.push_back(resizeCase("14 -> 46: PyTorch's fp32 index", {1, 4, 14, 14}, 46, 46, ResizeMode::Nearest));
  return cases;
}

}  // namespace cogstereo::check
