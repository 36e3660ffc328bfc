// Resize (bilinear align_corners=True, nearest): its kernel cases (ops/resize_cases.cpp), the
// C++ reference against digests of PyTorch's own outputs, an output too large for one storage
// binding (planned for the mobile profile, so on any driver), the FLOPs it reports, and the
// builder's checks.
#include <doctest/doctest.h>

#include "ops/ops.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"
#include "vk/device_profile.hpp"

using namespace testutil;

namespace {

// The input weights/tools/resize_digests.py builds in NumPy, value for value.
HostTensor digestInput(Shape s) {
  HostTensor t(s);
  for (int64_t i = 0; i < s.numel(); ++i)
    t.data[static_cast<size_t>(i)] = static_cast<float>((i * 7919 + 13) % 2001 - 1000) / 1000.0f;
  return t;
}

uint64_t fnv1a64(const HostTensor& t) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto* bytes = reinterpret_cast<const unsigned char*>(t.data.data());
  for (size_t i = 0; i < t.data.size() * sizeof(float); ++i) h = (h ^ bytes[i]) * 0x100000001b3ull;
  return h;
}

struct DigestCase {
  Shape x;
  int64_t outH, outW;
  ResizeMode mode;
  uint64_t torchDigest;  // FNV-1a 64 of torch 1.13's output bytes
};

// Printed by weights/tools/resize_digests.py with Debian's torch 1.13.
const DigestCase kTorchDigests[] = {
    {{2, 3, 5, 7}, 8, 12, ResizeMode::BilinearAlignCorners, 0x5426a270229f7053ull},
    {{1, 1, 5, 7}, 8, 12, ResizeMode::BilinearAlignCorners, 0xfbf696878efb0ab2ull},
    {{1, 2, 19, 25}, 37, 49, ResizeMode::BilinearAlignCorners, 0x7246c6406fec063aull},
    {{1, 2, 40, 50}, 21, 25, ResizeMode::BilinearAlignCorners, 0xdd39462bd3029310ull},
    {{1, 3, 7, 11}, 1, 1, ResizeMode::BilinearAlignCorners, 0x378db3dadb4460adull},
    {{1, 2, 1, 1}, 3, 4, ResizeMode::BilinearAlignCorners, 0x6a2719696b63ac45ull},
    {{1, 2, 5, 7}, 11, 3, ResizeMode::Nearest, 0xfadc1123326da3d7ull},
    {{1, 2, 13, 17}, 6, 40, ResizeMode::Nearest, 0x2e6714a5e6f228b6ull},
    {{1, 1, 3, 7}, 29, 11, ResizeMode::Nearest, 0x402cb86ad1792cd4ull},
    {{1, 2, 14, 9}, 46, 20, ResizeMode::Nearest, 0x2334bedb10d7bf09ull},
};

}  // namespace

TEST_CASE("the resize reference reproduces PyTorch's CPU outputs bit for bit") {
  for (const DigestCase& c : kTorchDigests) {
    CAPTURE(c.x.str());
    CAPTURE(c.outH);
    CAPTURE(c.outW);
    CHECK(fnv1a64(cogstereo::ops::referenceResize(digestInput(c.x), c.outH, c.outW, c.mode)) == c.torchDigest);
  }
}

TEST_CASE("resize matches the reference on its kernel cases") { checkKernelCases(OpKind::Resize); }

TEST_CASE("resize reports 9 FLOPs per bilinear output and none for nearest") {
  const DeviceInfo& dev = context().device();
  auto flops = [&](ResizeMode mode) {
    Graph g;
    g.resize(g.input("x", {1, 3, 4, 5}), 8, 10, mode);
    return cogstereo::ops::planNode(g, 0, {&dev, false}).flops;
  };
  CHECK(flops(ResizeMode::BilinearAlignCorners) == 9.0 * 3 * 8 * 10);
  CHECK(flops(ResizeMode::Nearest) == 0.0);
}

TEST_CASE("resize rejects an empty output size with a clear message") {
  Graph g;
  auto x = g.input("x", {1, 4, 6, 6});
  CHECK_THROWS_WITH(g.resize(x, 0, 5, ResizeMode::Nearest, "up"), "up: output size 0x5 must be at least 1x1");
  CHECK_THROWS_WITH(g.resize(x, 3, -1, ResizeMode::BilinearAlignCorners, "up2"),
                    "up2: output size 3x-1 must be at least 1x1");
}

TEST_CASE("an output larger than one storage binding is written in plane slices") {
  // DAv2-L's head resize writes 1x128x518x686 (173 MiB). Planned for the mobile profile, any
  // driver binds at most 128 MiB, so 96 channels exceed one binding, and slices start at
  // 256-byte multiples: every 4th plane. The graph is the plain resize, no probe, to keep
  // memory low.
  CompileOptions options = poisoned();
  options.deviceProfile = DeviceProfile::Mobile;
  const DeviceInfo planned = cogstereo::vk::profiledDevice(context().device(), DeviceProfile::Mobile);
  const int64_t channels = 4 * static_cast<int64_t>(planned.maxStorageBufferRange / (518 * 686 * 16) + 1);
  const HostTensor x = randomTensor({1, channels, 296, 392}, 9);
  Graph g;
  g.output("y", g.resize(g.input("x", x.shape), 518, 686, ResizeMode::BilinearAlignCorners));
  Executor exec(context(), g, options);
  const HostTensor y = exec.run({{"x", x}}).at("y");
  const HostTensor ref = cogstereo::ops::referenceResize(x, 518, 686, ResizeMode::BilinearAlignCorners);
  const Comparison cmp = compare(y, ref, {3e-7, 0.0});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}
