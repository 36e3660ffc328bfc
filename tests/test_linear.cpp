// Linear layers (the 1x1 case of the GEMM kernel) over token matrices {B, K, 1, M}.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runLinear(const HostTensor& x, const HostTensor& w, const HostTensor& b, ActivationSpec act, bool shared) {
  Graph g;
  g.output("y", g.linear(g.input("x", x.shape), g.constant("w", w), g.constant("b", b), act));
  CompileOptions o = poisoned();
  o.useSharedMemory = shared;
  Executor exec(context(), g, o);
  return exec.run({{"x", x}}).at("y");
}

struct LinearCase {
  int64_t batch, m, k, n;
};
const LinearCase kCases[] = {{1, 37, 64, 96}, {1, 1, 8, 4}, {2, 75, 30, 45}, {1, 137, 384, 130}, {3, 9, 3, 1}};

}  // namespace

TEST_CASE("linear equals the reference: exact inputs bit for bit, random within tolerance") {
  for (const LinearCase& c : kCases)
    for (bool shared : {false, true}) {
      CAPTURE(c.m);
      CAPTURE(c.k);
      CAPTURE(c.n);
      CAPTURE(shared);
      const Shape xs{c.batch, c.k, 1, c.m}, ws{c.n, c.k, 1, 1}, bs{1, c.n, 1, 1};
      {
        const HostTensor x = exactTensor(xs, 1), w = exactTensor(ws, 2), b = exactTensor(bs, 3);
        const HostTensor r = cogstereo::ops::referenceConv2d(x, w, &b, {}, {});
        CHECK(mismatches(runLinear(x, w, b, {}, shared), r) == 0);
      }
      {
        const HostTensor x = randomTensor(xs, 4), w = randomTensor(ws, 5, -0.2f, 0.2f), b = randomTensor(bs, 6);
        const HostTensor r = cogstereo::ops::referenceConv2d(x, w, &b, {}, {Activation::GELU});
        const Comparison cmp = compare(runLinear(x, w, b, {Activation::GELU}, shared), r, {1e-5, 1e-5});
        CHECK_MESSAGE(cmp.violations == 0, cmp.str());
      }
    }
}

TEST_CASE("linear rejects weights that do not fit the token matrix") {
  Graph g;
  auto x = g.input("x", {1, 64, 1, 10});
  CHECK_THROWS_WITH(g.linear(x, g.constant("w", HostTensor({32, 48, 1, 1})), std::nullopt, {}, "proj"),
                    doctest::Contains("proj: weight 32x48x1x1 does not fit input 1x64x1x10; expected {N, 64, 1, 1}"));
  auto img = g.input("img", {1, 64, 4, 10});
  CHECK_THROWS_WITH(g.linear(img, g.constant("w2", HostTensor({32, 64, 1, 1})), std::nullopt, {}, "proj2"),
                    doctest::Contains("proj2: linear takes a token matrix {B, K, 1, M}, got 1x64x4x10"));
}
