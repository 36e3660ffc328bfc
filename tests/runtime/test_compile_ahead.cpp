// The warm-up's helper devices (graph/compile_ahead.hpp): they take every pipeline they are
// handed, one that fails stops without taking the compile down, and on lavapipe the code they
// compile is what the graph's own device looks up in Mesa's shader cache.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include "graph/compile_ahead.hpp"
#include "test_util.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"
#include "vk/device_info.hpp"
#include "vk/handles.hpp"
#include "vk/mesa_cache.hpp"

using namespace testutil;
namespace fs = std::filesystem;
using cogstereo::graph::AheadBinding;
using cogstereo::graph::AheadDispatch;
using cogstereo::graph::compileAhead;

namespace {

// bench_copy pipelines that differ in a specialization constant, values no other test uses.
std::vector<cogstereo::vk::PipelineDesc> copyPipelines(uint32_t first, uint32_t count) {
  const cogstereo::vk::ShaderInterface& iface = cogstereo::vk::shaderInterface(cogstereo::vk::Shader::bench_copy);
  std::vector<cogstereo::vk::PipelineDesc> descs;
  for (uint32_t v = first; v < first + count; ++v) {
    cogstereo::vk::PipelineDesc d{
        cogstereo::vk::Shader::bench_copy, cogstereo::vk::Reads::Texel, {}, iface.bindings, iface.pushBytes};
    for (const auto& sc : iface.spec) d.spec.push_back(sc.name == "PER_INVOCATION" ? v : sc.defaultBits);
    descs.push_back(d);
  }
  return descs;
}

// Each pipeline's bindings in one 64 KiB range of `memory`, texel ones as fp32 vec4 views.
std::vector<AheadDispatch> dispatchesOf(const std::vector<cogstereo::vk::PipelineDesc>& descs,
                                        const cogstereo::vk::OwnedAllocation& memory) {
  std::vector<AheadDispatch> out;
  for (size_t i = 0; i < descs.size(); ++i) {
    AheadDispatch d{i, &descs[i], {}};
    for (cogstereo::vk::BindingType t : descs[i].bindings)
      d.bindings.push_back(
          {{memory.range(),
            t == cogstereo::vk::BindingType::TexelBuffer ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_UNDEFINED},
           memory->size});
    out.push_back(d);
  }
  return out;
}

// The files of a Mesa shader cache once its writes (queued on a thread of Mesa's) have settled:
// the count no longer changes for half a second.
size_t settledCacheFiles(const fs::path& dir) {
  const auto count = [&] {
    size_t n = 0;
    if (fs::exists(dir))
      for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
    return n;
  };
  size_t last = count();
  for (int stable = 0, polls = 0; stable < 10 && polls < 400; ++polls) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const size_t now = count();
    stable = now == last ? stable + 1 : 0;
    last = now;
  }
  return last;
}

// A fresh Mesa shader cache for the Contexts made while it lives.
class FreshMesaCache {
 public:
  explicit FreshMesaCache(const std::string& name) : dir_(makeDir(name)), scoped_(dir_) {}
  ~FreshMesaCache() { fs::remove_all(dir_); }
  const fs::path& dir() const { return dir_; }

 private:
  static fs::path makeDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("cogstereo_mesa_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }
  fs::path dir_;
  cogstereo::vk::ScopedMesaCacheDir scoped_;
};

// Convolutions of four shapes and an activation: several pipelines.
Graph severalKernels() {
  Graph g;
  TensorRef t = g.input("x", {1, 8, 20, 20});
  int c = 8;
  for (int i = 0; i < 4; ++i) {
    const int next = 8 + 4 * i;
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({next, c, 3, 3}, 80 + i, -0.2f, 0.2f)),
                 std::nullopt, {.strideH = 1 + i % 2, .strideW = 1 + i % 2, .padH = 1, .padW = 1}, {Activation::Tanh});
    c = next;
  }
  g.output("y", g.activation(t, {Activation::ReLU}));
  return g;
}

}  // namespace

TEST_CASE("warm-up helpers: helper devices alone compile every pipeline handed to them") {
  Context& ctx = context();
  cogstereo::vk::OwnedAllocation memory(*ctx.impl().allocator, 64 << 10, cogstereo::vk::MemoryUsage::Device, "test");
  const auto descs = copyPipelines(301, 6);
  const std::vector<AheadDispatch> dispatches = dispatchesOf(descs, memory);
  const cogstereo::graph::AheadReport r = compileAhead(ctx.impl(), dispatches, 2, {});
  CHECK(r.failure.empty());
  CHECK(r.devices == 2);
  CHECK(r.byHelpers == std::vector<size_t>{0, 1, 2, 3, 4, 5});
}

TEST_CASE("warm-up helpers: a helper that fails stops, the others and the graph's device go on") {
  Context& ctx = context();
  cogstereo::vk::OwnedAllocation memory(*ctx.impl().allocator, 64 << 10, cogstereo::vk::MemoryUsage::Device, "test");
  const auto descs = copyPipelines(311, 8);
  std::vector<AheadDispatch> dispatches = dispatchesOf(descs, memory);
  // A binding in a buffer of its own whose mirror no device can hold: the helper that takes
  // dispatch 3 runs out of memory (a buffer already mirrored would not be mirrored again).
  cogstereo::vk::Allocator& allocator = *ctx.impl().allocator;
  const cogstereo::vk::Allocation own = allocator.allocateBlock(64 << 10, cogstereo::vk::MemoryUsage::Device, "test");
  dispatches[3].bindings[0] = {{{own.buffer, 0, own.size}, dispatches[3].bindings[0].binding.texelFormat}, 1ull << 60};
  const cogstereo::graph::AheadReport alone =
      compileAhead(ctx.impl(), {dispatches.begin() + 3, dispatches.end()}, 1, {});
  CHECK(alone.devices == 1);
  CHECK(alone.byHelpers.empty());
  INFO(alone.failure);
  CHECK(alone.failure.find("a warm-up mirror buffer needs") != std::string::npos);
  CHECK(alone.failure.find("maxMemoryAllocationSize") != std::string::npos);

  // Each of the graph device's dispatches as slow as a compile: the helpers open after the first.
  std::vector<size_t> onGraph;
  const cogstereo::graph::AheadReport both = compileAhead(ctx.impl(), dispatches, 2, [&](size_t i) {
    onGraph.push_back(i);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  });
  CHECK(both.devices == 2);
  CHECK(onGraph.front() == 0);
  std::vector<size_t> all = onGraph;
  all.insert(all.end(), both.byHelpers.begin(), both.byHelpers.end());
  std::sort(all.begin(), all.end());
  // Dispatch 3 is the graph device's, or the failed helper's and undone; every other one is done once.
  all.erase(std::remove(all.begin(), all.end(), size_t{3}), all.end());
  CHECK(all == std::vector<size_t>{0, 1, 2, 4, 5, 6, 7});
  CHECK(std::count(both.byHelpers.begin(), both.byHelpers.end(), size_t{3}) == 0);
  allocator.free(own);
}

TEST_CASE(
    "warm-up helpers: none open while the graph's device finds every pipeline compiled, and its error stops them") {
  Context& ctx = context();
  cogstereo::vk::OwnedAllocation memory(*ctx.impl().allocator, 64 << 10, cogstereo::vk::MemoryUsage::Device, "test");
  const auto descs = copyPipelines(321, 6);
  const std::vector<AheadDispatch> dispatches = dispatchesOf(descs, memory);
  std::vector<size_t> onGraph;
  const cogstereo::graph::AheadReport r =
      compileAhead(ctx.impl(), dispatches, 2, [&](size_t i) { onGraph.push_back(i); });
  CHECK(r.devices == 0);
  CHECK(r.byHelpers.empty());
  CHECK(onGraph == std::vector<size_t>{0, 1, 2, 3, 4, 5});

  const std::string error = errorOfKind(ErrorKind::InvalidArgument, [&] {
    compileAhead(ctx.impl(), dispatches, 2, [](size_t i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(30));  // slow enough for the helpers to open
      if (i == 1) throw Error(ErrorKind::InvalidArgument, "stopped at dispatch 1");
    });
  });
  CHECK(error.find("stopped at dispatch 1") != std::string::npos);
}

TEST_CASE("warm-up helpers give the same bits, and on lavapipe the graph's device finds their code in Mesa's cache") {
  const Graph g = severalKernels();
  const HostTensor x = randomTensor({1, 8, 20, 20}, 9);
  // Each pipeline compiled once, by whichever device took it, leaves as many cache files as the
  // graph's device alone leaves; a helper bound differently would compile a second variant.
  struct Compiled {
    size_t cacheFiles = 0;
    WarmupReport helpers;
    std::vector<PipelineTiming> pipelines;
    size_t pipelineCount = 0;
    HostTensor y;
  };
  const auto compileWith = [&](unsigned helpers) {
    FreshMesaCache cache("helpers" + std::to_string(helpers));
    Context ctx;
    CompileOptions o;
    o.warmup = true;  // where the driver compiles at pipeline creation it would not run by itself
    o.warmupHelpers = helpers;
    Executor exec(ctx, g, o);
    Compiled c{settledCacheFiles(cache.dir()), exec.warmup(), exec.pipelineTimings(), exec.pipelineCount(), {}};
    c.y = exec.run({{"x", x}}).at("y");
    return c;
  };
  const Compiled alone = compileWith(0), helped = compileWith(3);
  CHECK(alone.helpers.devices == 0);
  CHECK(helped.helpers.failure.empty());
  // Every pipeline timed, each on the one device that ran its warm-up dispatch.
  for (const Compiled* c : {&alone, &helped}) {
    CHECK(c->pipelines.size() == c->pipelineCount);
    CHECK(std::count_if(c->pipelines.begin(), c->pipelines.end(), [](const PipelineTiming& p) { return p.onHelper; }) ==
          static_cast<long>(c->helpers.pipelines));
    for (const PipelineTiming& p : c->pipelines) {
      CHECK(p.createMs > 0);
      CHECK(p.firstDispatchMs > 0);
      CHECK(p.key.rfind(p.shader, 0) == 0);
    }
  }
  CHECK(sameBits(alone.y, helped.y));
  // Elsewhere no warm-up dispatch compiles (drivers compile at pipeline creation), so none opens.
  if (isLavapipe()) {
    CHECK(helped.helpers.devices == 3);
    CHECK(alone.cacheFiles > 0);
    CHECK(helped.cacheFiles == alone.cacheFiles);
    // Without any pipeline of theirs the count would prove nothing: on a cold cache each compile
    // takes the graph's device tens of milliseconds, time for the helpers to open and take some.
    CHECK(helped.helpers.pipelines > 0);
  }
}

TEST_CASE(
    "pipeline timings: each pipeline once, in the order of first dispatch, and no dispatch time without a warm-up") {
  CompileOptions o;
  o.warmup = false;
  Executor exec(context(), severalKernels(), o);
  const std::vector<PipelineTiming>& timings = exec.pipelineTimings();
  CHECK(timings.size() == exec.pipelineCount());
  std::set<std::string> keys;
  for (const PipelineTiming& p : timings) {
    CHECK(keys.insert(p.key).second);
    CHECK(p.createMs >= 0);  // 0 is possible: made by an earlier test's Executor on this Context
    CHECK(p.firstDispatchMs == 0);
    CHECK(!p.onHelper);
  }
  // The first pipeline dispatched is one of the first convolution's.
  const std::vector<std::string> first = exec.shadersOf("conv2d_0");
  REQUIRE(!first.empty());
  CHECK(std::find(first.begin(), first.end(), timings.front().shader) != first.end());
}

TEST_CASE("the warm-up runs by default only where the driver compiles at first dispatch, and changes no bits") {
  const Graph g = severalKernels();
  const HostTensor x = randomTensor({1, 8, 20, 20}, 9);
  Context& ctx = context();
  Executor byDriver(ctx, g);
  CHECK(byDriver.warmup().dispatched == cogstereo::vk::compilesAtFirstDispatch(ctx.device()));
  const HostTensor y = byDriver.run({{"x", x}}).at("y");
  for (bool on : {false, true}) {
    CAPTURE(on);
    CompileOptions o;
    o.warmup = on;
    Executor exec(ctx, g, o);
    CHECK(exec.warmup().dispatched == on);
    for (const PipelineTiming& p : exec.pipelineTimings()) CHECK((p.firstDispatchMs > 0) == on);
    CHECK(sameBits(exec.run({{"x", x}}).at("y"), y));
  }
}
