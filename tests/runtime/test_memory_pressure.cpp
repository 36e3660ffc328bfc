// Device memory exhaustion, on any driver, under a heap limit (ContextOptions::deviceMemoryLimit):
// the error names what was asked for, the heap and what is in use; what a failed compile had
// allocated is freed; and the Context goes on to compile and run a graph that fits.
#include <doctest/doctest.h>

#include "test_util.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"
#include "vk/memory_limit.hpp"

using namespace testutil;
using cogstereo::vk::MemoryUsage;

namespace {

// Six 3x3 convolutions of 16 channels: each activation is 64 bytes a pixel in NC4HW4.
Graph convChain(int64_t h, int64_t w) {
  Graph g;
  TensorRef t = g.input("x", {1, 16, h, w});
  for (int i = 0; i < 6; ++i)
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({16, 16, 3, 3}, 40 + i, -0.2f, 0.2f)),
                 std::nullopt, {.padH = 1, .padW = 1}, {Activation::Tanh});
  g.output("y", t);
  return g;
}

ContextOptions limitedTo(uint64_t bytes) {
  ContextOptions o;
  o.deviceMemoryLimit = bytes;
  o.validation = true;
  return o;
}

uint64_t reserved(Context& ctx) { return ctx.impl().allocator->stats().reservedBytes; }

std::string outOfMemoryError(const std::function<void()>& f) { return errorOfKind(ErrorKind::OutOfMemory, f); }

bool has(const std::string& text, const std::string& part) {
  INFO(text);
  return text.find(part) != std::string::npos;
}

// The bits the unlimited shared Context gives: a limit changes where memory comes from, not
// what the kernels compute.
HostTensor unlimited(const Graph& g, const HostTensor& x) { return Executor(context(), g).run({{"x", x}}).at("y"); }

}  // namespace

TEST_CASE("device memory: a graph larger than the limited heap is refused before anything is allocated") {
  Context ctx(limitedTo(6ull << 20));
  CHECK(ctx.device().deviceLocalBytes == 6ull << 20);
  const Graph big = convChain(256, 256);  // 4 MiB per activation
  const std::string message = outOfMemoryError([&] { Executor(ctx, big); });
  CHECK(has(message, "the graph needs"));
  CHECK(has(message, "of device memory (weights "));
  CHECK(has(message, ", activations "));
  CHECK(has(message, "heap 0 ("));
  CHECK(has(message, "limited to 6.0 MiB by the device memory limit"));
  CHECK(reserved(ctx) == 0);

  const Graph small = convChain(64, 64);
  const HostTensor x = randomTensor({1, 16, 64, 64}, 9);
  CHECK(sameBits(Executor(ctx, small).run({{"x", x}}).at("y"), unlimited(small, x)));
  CHECK(ctx.validationMessages().empty());
}

TEST_CASE(
    "device memory: a graph that fits the heap but not beside another fails, frees its memory, and fits once that one "
    "goes") {
  const Graph g = convChain(96, 96);
  const HostTensor x = randomTensor({1, 16, 96, 96}, 10);
  // What one compiled copy of g takes from the heap, where every block is of its request's size
  // (a limit under the allocator's 64 MiB blocks).
  uint64_t held = 0;
  {
    Context roomy(limitedTo(63ull << 20));
    Executor probe(roomy, g);
    held = reserved(roomy);
  }
  const uint64_t limit = held * 3 / 2;  // room for one copy, not two
  INFO("one compiled graph holds " << held << " bytes; the limit is " << limit);
  Context ctx(limitedTo(limit));
  auto first = std::make_unique<Executor>(ctx, g);
  REQUIRE(reserved(ctx) == held);

  const std::string message = outOfMemoryError([&] { Executor second(ctx, g); });
  CHECK(has(message, "the graph needs"));
  CHECK(has(message, "out of device memory: "));
  CHECK(has(message, " needs "));
  CHECK(has(message, "of which this Context holds"));
  CHECK(has(message, "limited to "));
  CHECK(reserved(ctx) == held);  // the failed compile's allocations went with it

  const HostTensor expected = unlimited(g, x);
  CHECK(sameBits(first->run({{"x", x}}).at("y"), expected));  // the first graph is untouched
  first.reset();
  CHECK(reserved(ctx) == 0);
  CHECK(sameBits(Executor(ctx, g).run({{"x", x}}).at("y"), expected));
  CHECK(ctx.validationMessages().empty());
}

TEST_CASE("device memory: under a limit smaller than a block the allocator takes blocks of the request's size") {
  Context ctx(limitedTo(3ull << 20));
  auto& alloc = *ctx.impl().allocator;
  CHECK(alloc.capacity(MemoryUsage::Device) == 3ull << 20);
  const auto a = alloc.allocate(1 << 20, MemoryUsage::Device, "a");
  const auto b = alloc.allocate(3 << 19, MemoryUsage::Device, "b");  // 1.5 MiB: a block of 2 MiB
  CHECK(alloc.stats().reservedBytes == 3ull << 20);
  const auto c = alloc.allocate(1 << 10, MemoryUsage::Device, "c");  // fits in b's block
  CHECK(c.block == b.block);
  const std::string message =
      outOfMemoryError([&] { alloc.allocate(1 << 20, MemoryUsage::Device, "the last tensor"); });
  CHECK(has(message, "out of device memory: the last tensor needs 1.0 MiB from heap 0"));
  CHECK(has(message, "this Context holds 3.0 MiB and 0.0 MiB is free"));
  for (const auto& done : {a, b, c}) alloc.free(done);
  CHECK(alloc.stats().blocks == 0);
  const auto d = alloc.allocate(2 << 20, MemoryUsage::Device, "d");  // the freed heap is whole again
  alloc.free(d);
}

TEST_CASE("device memory: limits are read as bytes, K, M or G") {
  using cogstereo::vk::parseByteSize;
  CHECK(parseByteSize("1048576", "limit") == 1ull << 20);
  CHECK(parseByteSize("512M", "limit") == 512ull << 20);
  CHECK(parseByteSize("512MiB", "limit") == 512ull << 20);
  CHECK(parseByteSize("1.5G", "limit") == 3ull << 29);
  CHECK(parseByteSize("64KB", "limit") == 64ull << 10);
  for (const char* bad : {"", "0", "-5M", "12X", "M", "1e30G", "nan", "5 M"}) {
    INFO(bad);
    bool refused = false;
    try {
      parseByteSize(bad, "COGSTEREO_DEVICE_MEMORY_LIMIT");
    } catch (const Error& e) {
      refused =
          e.kind() == ErrorKind::InvalidArgument && std::string(e.what()).find("COGSTEREO_DEVICE_MEMORY_LIMIT '") == 0;
    }
    CHECK(refused);
  }
}
