// fp16 storage (CompileOptions::precision, runtime/graph/precision_plan.hpp): the host's
// conversion, which tensors the plan stores in fp16 and which it keeps fp32, both read paths
// giving the same bits, and a device that cannot read fp16 texel buffers refused by name.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <limits>

#include "graph/half_float.hpp"
#include "graph/precision_plan.hpp"
#include "ops/layout.hpp"
#include "test_util.hpp"

using namespace testutil;
using cogstereo::graph::floatToHalf;
using cogstereo::graph::halfToFloat;

TEST_CASE("floats convert to fp16 rounding to nearest even, and every fp16 value converts back exactly") {
  CHECK(floatToHalf(1.0f) == 0x3c00);
  CHECK(floatToHalf(-2.0f) == 0xc000);
  CHECK(floatToHalf(65504.0f) == 0x7bff);
  CHECK(floatToHalf(65519.0f) == 0x7bff);                    // below the midpoint to 65536
  CHECK(floatToHalf(65520.0f) == 0x7c00);                    // the midpoint rounds to even: infinity
  CHECK(floatToHalf(1.0f + 0x1p-11f) == 0x3c00);             // a tie, to the even 1.0
  CHECK(floatToHalf(1.0f + 3 * 0x1p-11f) == 0x3c02);         // a tie, to the even 1 + 2^-9
  CHECK(floatToHalf(1.0f + 0x1p-11f + 0x1p-20f) == 0x3c01);  // past the tie: up
  CHECK(floatToHalf(0x1p-24f) == 0x0001);                    // the smallest subnormal
  CHECK(floatToHalf(0x1p-25f) == 0x0000);                    // half of it, a tie: to zero
  CHECK(floatToHalf(3 * 0x1p-26f) == 0x0001);                // past half of it: up
  CHECK(floatToHalf(3 * 0x1p-25f) == 0x0002);                // 1.5 units, a tie: to the even 2
  CHECK(floatToHalf(0x1p-14f - 0x1p-30f) == 0x0400);         // rounds up into the normals
  CHECK(floatToHalf(-0.0f) == 0x8000);
  CHECK(floatToHalf(std::numeric_limits<float>::infinity()) == 0x7c00);
  CHECK(std::isnan(halfToFloat(floatToHalf(std::numeric_limits<float>::quiet_NaN()))));
  int exact = 0;
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const float f = halfToFloat(static_cast<uint16_t>(h));
    if (std::isnan(f)) continue;
    exact += floatToHalf(f) == h;
  }
  CHECK(exact == 0x10000 - 2046);  // all but the NaNs (exponent 31, mantissa 1..1023, either sign)
}

namespace {

// x -> conv a -> relu b (pinned) -> reshape c (a copy of b) -> conv d -> relu e -> output.
struct PinnedGraph {
  Graph g;
  TensorRef a, b, c, d, e;
  PinnedGraph() {
    const TensorRef x = g.input("x", {1, 8, 16, 16});
    const auto conv = [&](TensorRef in, uint32_t seed, const char* name) {
      return g.conv2d(in, g.constant(std::string(name) + ".w", randomTensor({8, 8, 3, 3}, seed, -0.2f, 0.2f)),
                      std::nullopt, {.padH = 1, .padW = 1}, {}, name);
    };
    a = conv(x, 1, "a");
    b = g.activation(a, {Activation::ReLU}, "b");
    g.keepFp32(b);
    c = g.reshape(b, {1, 8, 16, 16}, "c");
    d = conv(c, 2, "d");
    e = g.activation(d, {Activation::ReLU}, "e");
    g.output("y", e);
  }
};

uint64_t slotBytes(const Executor& exec, TensorRef t) {
  for (const MemoryPlan::Slot& s : exec.memoryPlan().slots)
    if (s.tensor == t.id) return s.bytes;
  return 0;
}

std::map<std::string, HostTensor> runWith(const Graph& g, TensorReads reads) {
  CompileOptions o = poisoned();
  o.precision = Precision::FP16;
  o.tensorReads = reads;
  Executor exec(context(), g, o);
  return exec.run({{"x", randomTensor({1, 8, 16, 16}, 3)}});
}

}  // namespace

TEST_CASE("fp16 storage halves what it may and keeps fp32 what is pinned, copied from pinned, or a graph output") {
  const PinnedGraph p;
  CompileOptions o = poisoned();
  o.precision = Precision::FP16;
  Executor exec(context(), p.g, o);
  const uint64_t texels = 2 * 16 * 16, align = context().device().offsetAlignment();
  const auto stored = [&](uint64_t texelBytes) { return (texels * texelBytes + align - 1) / align * align; };
  CHECK(slotBytes(exec, p.a) == stored(8));   // between two kernels: fp16
  CHECK(slotBytes(exec, p.b) == stored(16));  // Graph::keepFp32
  CHECK(slotBytes(exec, p.c) == stored(16));  // a buffer copy of b cannot convert
  CHECK(slotBytes(exec, p.d) == stored(8));
  CHECK(slotBytes(exec, p.e) == stored(16));  // the host reads outputs as fp32
  const auto out = exec.run({{"x", randomTensor({1, 8, 16, 16}, 3)}});
  CHECK(allFinite(out.at("y")));
  // Against the fp32 run: a and d rounded once each to fp16, well within 1e-2 of the range.
  CompileOptions fp32 = poisoned();
  Executor full(context(), p.g, fp32);
  const HostTensor want = full.run({{"x", randomTensor({1, 8, 16, 16}, 3)}}).at("y");
  double range = 0;
  for (float v : want.data) range = std::max(range, double(std::fabs(v)));
  const Comparison c = compare(out.at("y"), want, {1e-2 * range, 0.0});
  CHECK_MESSAGE(c.violations == 0, c.str());
  CHECK(c.maxAbs > 0.0);  // fp16 did round something
}

TEST_CASE("fp16 tensors read through texel buffers and through storage buffers give the same bits") {
  const PinnedGraph p;
  CHECK(sameBits(runWith(p.g, TensorReads::TexelBuffers).at("y"), runWith(p.g, TensorReads::StorageBuffers).at("y")));
}

TEST_CASE("fp16 storage on a device without fp16 texel buffers is refused, naming the device and the format") {
  const PinnedGraph p;
  DeviceInfo lacking = context().device();
  lacking.rgba16fUniformTexelBuffer = false;
  std::vector<cogstereo::ops::NodeKernels> kernels;
  cogstereo::graph::ConstantPool constants;
  for (int n = 0; n < static_cast<int>(p.g.nodes().size()); ++n) {
    kernels.push_back(cogstereo::ops::planNode(p.g, n, {&lacking, false}));
    constants.add(p.g, n, kernels.back());
  }
  const std::string expected = "device '" + lacking.name + "' cannot read R16G16B16A16_SFLOAT uniform texel buffers";
  CHECK_THROWS_WITH(cogstereo::graph::planPrecision(p.g, kernels, constants, Precision::FP16, lacking),
                    doctest::Contains(expected.c_str()));
  CHECK_NOTHROW(cogstereo::graph::planPrecision(p.g, kernels, constants, Precision::FP32, lacking));
}
