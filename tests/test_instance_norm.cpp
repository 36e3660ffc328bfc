// InstanceNorm2d (affine=False) against the C++ reference (statistics in double): IGEV's
// 120x160 planes, channel counts with padding lanes, batch 2, large means where a one-pass
// fp32 variance would cancel, the fused activations, and determinism across runs.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct Run {
  HostTensor y, probe;
};

Run runInstanceNorm(const HostTensor& x, ActivationSpec act = {}, float eps = 1e-5f) {
  Graph g;
  auto y = g.instanceNorm(g.input("x", x.shape), eps, act);
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, poisoned());
  auto out = exec.run({{"x", x}});
  return {out.at("y"), out.at("probe")};
}

struct InCase {
  const char* name;
  Shape x;
  float lo, hi;
  ActivationSpec act;
};

const InCase kCases[] = {
    {"IGEV conv4, 48 ch at 120x160, LeakyReLU", {1, 48, 120, 160}, -2.0f, 2.0f, {Activation::LeakyReLU, 0.01f}},
    {"stem, 3 ch, batch 2, ReLU", {2, 3, 37, 41}, -1.0f, 1.0f, {Activation::ReLU}},
    {"5 ch, 2x1 plane", {1, 5, 2, 1}, -1.0f, 1.0f, {}},
    {"mean 100, 6 ch, 120x160", {1, 6, 120, 160}, 99.0f, 101.0f, {}},
    {"mean -3000, 7 ch, batch 2", {2, 7, 33, 65}, -3001.0f, -2999.0f, {Activation::LeakyReLU, 0.01f}},
    {"1 ch, 1x19 plane, sigmoid (padding lanes stay zero)", {1, 1, 1, 19}, -3.0f, 3.0f, {Activation::Sigmoid}},
};

}  // namespace

TEST_CASE("instance norm matches the double-precision reference on IGEV's planes and edge sizes") {
  for (const InCase& c : kCases) {
    const std::string name = c.name;
    CAPTURE(name);
    const HostTensor x = randomTensor(c.x, 1, c.lo, c.hi);
    const Run r = runInstanceNorm(x, c.act);
    const Comparison cmp = compare(r.y, cogstereo::ops::referenceInstanceNorm(x, 1e-5f, c.act), {1e-5, 1e-5});
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
    CHECK(allFinite(r.probe));
  }
}

TEST_CASE("instance norm of a constant plane is zero, and eps is honoured") {
  const Shape s{1, 4, 3, 5};
  CHECK(mismatches(runInstanceNorm(HostTensor(s, 7.25f)).y, HostTensor(s, 0.0f)) == 0);
  // A variance comparable to eps: the result depends on eps through the reference's formula.
  const HostTensor small = randomTensor(s, 2, -3e-3f, 3e-3f);
  const Comparison cmp =
      compare(runInstanceNorm(small).y, cogstereo::ops::referenceInstanceNorm(small, 1e-5f, {}), {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

TEST_CASE("instance norm is deterministic: two runs give the same bits") {
  const HostTensor x = randomTensor({1, 9, 60, 80}, 3);
  CHECK(sameBits(runInstanceNorm(x).y, runInstanceNorm(x).y));
}

TEST_CASE("instance norm rejects a single-pixel plane and a non-positive eps with a clear message") {
  Graph g;
  CHECK_THROWS_WITH(g.instanceNorm(g.input("x", {2, 8, 1, 1}), 1e-5f, {}, "in_a"),
                    "in_a: instance norm needs more than 1 spatial element, got 2x8x1x1");
  CHECK_THROWS_WITH(g.instanceNorm(g.input("y", {1, 8, 2, 2}), 0.0f, {}, "in_b"), "in_b: eps must be positive");
}
