// Geometry lookup (IGEV's pyramid sampling; the reference builds both pyramids explicitly,
// the kernel pools on the fly): disparities negative, past the depth and at or just below
// integers, group counts and widths off the texel size, batch 2, 1 to 4 levels, radius 0 to 4;
// and the correlation alone (RAFT-Stereo's lookup, no volume).
#include <iterator>

#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

struct Lookup {
  int64_t n, groups, depth, h, w;
  int levels, radius;
};

// groups 0: the correlation lookup, without a volume.
TensorRef lookup(CaseGraph& cg, const Lookup& l, TensorRef disp) {
  if (l.groups == 0)
    return cg.graph.correlationLookup(cg.input("corr", {l.n, l.w, l.h, l.w}, -8.0f, 8.0f), disp, l.levels, l.radius);
  const TensorRef geo = cg.input("geo", {.n = l.n, .c = l.groups, .h = l.h, .w = l.w, .d = l.depth});
  const TensorRef corr = cg.input("corr", {l.n, l.w, l.h, l.w}, -8.0f, 8.0f);
  return cg.graph.geometryLookup(geo, corr, disp, l.levels, l.radius);
}

// Exact data (pooled and interpolated in multiples of 2^-k) are exact in fp32; random data
// within 1e-5, equal where nothing fuses.
const Rule kRule{.tolerance = {1e-5, 1e-5}};

// Random disparities in [dispLo, dispHi].
KernelCase lookupCase(std::string name, Lookup l, float dispLo, float dispHi) {
  return {.name = std::move(name),
          .build =
              [=](CaseGraph& cg) {
                cg.output("f", lookup(cg, l, cg.input("disp", {l.n, 1, l.h, l.w}, dispLo, dispHi)));
              },
          .rule = kRule};
}

// Disparities at integers and one float below them, where d / 2^i + j rounds across an integer.
// Not exact arithmetic: random data only.
KernelCase nearIntegerCase() {
  const Lookup l{1, 8, 24, 2, 12, 2, 4};
  return {.name = "integer disparities and just below them",
          .build =
              [=](CaseGraph& cg) {
                const float values[] = {0.0f,  1.0f,       3.0f,         0.99999994f, 2.9999998f, 5.9999995f,
                                        23.0f, 22.999998f, -0.99999994f, 11.999999f,  7.5f,       -4.0f};
                HostTensor disp({l.n, 1, l.h, l.w});
                for (size_t k = 0; k < disp.data.size(); ++k) disp.data[k] = values[k % std::size(values)];
                cg.output("f", lookup(cg, l, cg.input("disp", std::move(disp))));
              },
          .rule = kRule,
          .fills = {Fill::Random}};
}

}  // namespace

std::vector<KernelCase> kernelCasesGeometryLookup() {
  return {
      lookupCase("IGEV: 8 groups, 48 deep, levels 2, radius 4", {1, 8, 48, 4, 40, 2, 4}, -6.0f, 54.0f),
      lookupCase("5 groups (channels straddle texels), odd sizes, levels 3, batch 2", {2, 5, 7, 3, 9, 3, 1}, -2.0f,
                 9.0f),
      lookupCase("1 group, radius 0, one level", {1, 1, 3, 2, 5, 1, 0}, -1.5f, 4.5f),
      lookupCase("4 levels, 17 deep, 19 wide", {1, 4, 17, 2, 19, 4, 2}, -3.0f, 20.0f),
      lookupCase("tiny IGEV: 8 groups, 16 deep, levels 2, radius 2", {1, 8, 16, 3, 24, 2, 2}, 0.0f, 16.0f),
      nearIntegerCase(),
      lookupCase("RAFT-Stereo: the correlation alone, 4 levels, radius 4", {1, 0, 1, 3, 40, 4, 4}, -4.0f, 44.0f),
      lookupCase("the correlation alone, 19 wide, 3 levels, radius 1, batch 2", {2, 0, 1, 2, 19, 3, 1}, -2.0f, 21.0f),
  };
}

}  // namespace cogstereo::check
