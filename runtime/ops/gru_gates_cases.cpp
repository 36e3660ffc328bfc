// ConvGRU gates, reset r * h and update ((1 - z) * h) + (z * q) with zr = cat[z, r]: IGEV's
// hidden state, batch 2 with odd sizes, and every C % 4, where r's lanes straddle texels.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

namespace {

// The kernels do the reference's multiplies and adds in its order, so on any driver both fills
// must give the reference's values: a tolerance of 0.
const Rule kEqual{.tolerance = {0.0, 0.0}};

struct Gates {
  TensorRef zr, h;
};

Gates gateInputs(CaseGraph& cg, Shape h) {
  const Shape zr{h.n, 2 * h.c, h.h, h.w};
  return {cg.input("zr", zr, 0.0f, 1.0f), cg.input("h", h)};  // zr: sigmoid outputs
}

// IGEV's hidden state at 1/16 of 240x320, batch 2 with odd sizes, then C % 4 = 1 (r starts in
// z's last texel), 2, 3 and one channel (z and r share a texel).
struct GateShape {
  const char* name;
  Shape h;
};
const GateShape kShapes[] = {
    {"IGEV: 128 ch at 15x20", {1, 128, 15, 20}},
    {"batch 2, 8 ch, 7x9", {2, 8, 7, 9}},
    {"C % 4 == 1, batch 2", {2, 5, 3, 7}},
    {"C % 4 == 2", {1, 6, 5, 5}},
    {"C % 4 == 3", {1, 3, 1, 11}},
    {"one channel", {1, 1, 2, 2}},
};

// One case per shape: gate(cg, h) builds the gate's output for hidden state shape h.
std::vector<KernelCase> overShapes(void (*gate)(CaseGraph&, Shape)) {
  std::vector<KernelCase> cases;
  for (const GateShape& s : kShapes)
    cases.push_back({.name = s.name, .build = [gate, h = s.h](CaseGraph& cg) { gate(cg, h); }, .rule = kEqual});
  return cases;
}

}  // namespace

std::vector<KernelCase> kernelCasesGruReset() {
  return overShapes([](CaseGraph& cg, Shape h) {
    const Gates in = gateInputs(cg, h);
    cg.output("reset", cg.graph.gruReset(in.zr, in.h));
  });
}

std::vector<KernelCase> kernelCasesGruUpdate() {
  return overShapes([](CaseGraph& cg, Shape h) {
    const Gates in = gateInputs(cg, h);
    cg.output("update", cg.graph.gruUpdate(in.h, in.zr, cg.input("q", h)));
  });
}

}  // namespace cogstereo::check
