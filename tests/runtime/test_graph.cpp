// Whole graphs: device against the CPU reference run, record once and run many, memory plan.
#include <doctest/doctest.h>

#include "graph/constant_pool.hpp"
#include "graph/memory_plan.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"
#include "tools/sample_graph.hpp"
#include "vk/context_impl.hpp"
#include "vk/pipeline.hpp"
#include "vk/shader_interface.hpp"

using namespace testutil;

TEST_CASE("the sample graph matches the reference run, stage by stage outputs") {
  const Graph g = buildSampleGraph();
  Executor exec(context(), g, poisoned());
  const HostTensor image = randomTensor(sampleInputShape(), 21);
  const auto out = exec.run({{"image", image}});
  const auto ref = cogstereo::ops::referenceRun(g, {{"image", image}});
  REQUIRE(out.size() == 2);
  for (const auto& [output, t] : ref) {
    const std::string& name = output;  // CAPTURE's lambda cannot take a binding in Clang 14
    CAPTURE(name);
    const Comparison cmp = compare(out.at(name), t, {1e-5, 1e-5});
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
  }
}

TEST_CASE("a compiled graph runs many times: same inputs give the same bits, new inputs new results") {
  const Graph g = buildSampleGraph();
  Executor exec(context(), g, poisoned());
  const HostTensor a = randomTensor(sampleInputShape(), 1), b = randomTensor(sampleInputShape(), 2);
  const auto ra1 = exec.run({{"image", a}});
  const auto rb = exec.run({{"image", b}});
  const auto ra2 = exec.run({{"image", a}});
  CHECK(sameBits(ra1.at("features"), ra2.at("features")));
  CHECK(sameBits(ra1.at("gate"), ra2.at("gate")));
  CHECK(mismatches(ra1.at("features"), rb.at("features")) > 0);
  const auto refB = cogstereo::ops::referenceRun(g, {{"image", b}});
  CHECK(compare(rb.at("features"), refB.at("features"), {1e-5, 1e-5}).violations == 0);
}

TEST_CASE("the executor's memory plan aliases dead tensors and never overlaps live ones") {
  // A chain of 12 same-sized layers: with aliasing two or three buffers suffice.
  Graph g;
  auto x = g.input("x", {1, 16, 20, 20});
  TensorRef t = x;
  for (int i = 0; i < 12; ++i)
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({16, 16, 3, 3}, i, -0.2f, 0.2f)), std::nullopt,
                 {.padH = 1, .padW = 1}, {Activation::ReLU});
  g.output("y", t);
  CompileOptions o = poisoned();
  o.winograd = false;  // tensors only: Winograd's scratch has its own test (test_conv2d_winograd.cpp)
  Executor exec(context(), g, o);
  const MemoryPlan& plan = exec.memoryPlan();
  CHECK(cogstereo::graph::planIsSound(plan));
  CHECK(plan.slots.size() == 13);
  CHECK(plan.totalBytes() <= plan.unaliasedBytes() * 3 / 13);
  const HostTensor in = randomTensor({1, 16, 20, 20}, 3);
  const Comparison cmp =
      compare(exec.run({{"x", in}}).at("y"), cogstereo::ops::referenceRun(g, {{"x", in}}).at("y"), {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

TEST_CASE("activation memory split across arenas still computes the same result") {
  const Graph g = buildSampleGraph();
  CompileOptions small = poisoned();
  small.maxArenaBytes = 64 << 10;  // far below the graph's need: forces several arenas
  Executor split(context(), g, small);
  Executor whole(context(), g, poisoned());
  CHECK(split.memoryPlan().arenaBytes.size() > 1);
  CHECK(cogstereo::graph::planIsSound(split.memoryPlan()));
  const HostTensor image = randomTensor(sampleInputShape(), 8);
  CHECK(sameBits(split.run({{"image", image}}).at("features"), whole.run({{"image", image}}).at("features")));
}

TEST_CASE("an input can be an output, and unused inputs are accepted") {
  Graph g;
  auto a = g.input("a", {1, 5, 2, 3});
  g.input("unused", {1, 1, 1, 1});
  g.output("same", a);
  g.output("relu", g.activation(a, {Activation::ReLU}));
  Executor exec(context(), g, poisoned());
  const HostTensor in = randomTensor({1, 5, 2, 3}, 1);
  const auto out = exec.run({{"a", in}, {"unused", HostTensor({1, 1, 1, 1})}});
  CHECK(sameBits(out.at("same"), in));
  CHECK(mismatches(out.at("relu"), cogstereo::ops::referenceActivation(in, {Activation::ReLU})) == 0);
}

TEST_CASE("profiling reports one timing per node") {
  const Graph g = buildSampleGraph();
  CompileOptions o;
  o.profile = true;
  Executor exec(context(), g, o);
  exec.run({{"image", randomTensor(sampleInputShape(), 1)}});
  if (!context().device().timestamps) {
    CHECK(exec.lastTimings().empty());
    return;
  }
  REQUIRE(exec.lastTimings().size() == g.nodes().size());
  for (const auto& t : exec.lastTimings()) CHECK(t.ms >= 0.0);
  CHECK(exec.lastTimings()[0].node == "stem");
  CHECK(exec.lastTimings()[0].gflop > 0.0);
}

TEST_CASE("identical node configurations share one pipeline") {
  Graph g;
  auto x = g.input("x", {1, 8, 6, 6});
  auto a = g.activation(x, {Activation::ReLU});
  auto b = g.activation(a, {Activation::ReLU});
  auto c = g.activation(b, {Activation::Sigmoid});
  g.output("y", c);
  Executor exec(context(), g);
  CHECK(exec.pipelineCount() == 2);
}

TEST_CASE("pipelines created side by side on several threads are the ones get() then finds") {
  cogstereo::vk::PipelineRegistry& registry = *context().impl().pipelines;
  const cogstereo::vk::ShaderInterface& iface = cogstereo::vk::shaderInterface(cogstereo::vk::Shader::bench_copy);
  std::vector<cogstereo::vk::PipelineDesc> descs;
  for (uint32_t perInvocation = 101; perInvocation <= 106; ++perInvocation) {  // values no other test uses
    cogstereo::vk::PipelineDesc d{
        cogstereo::vk::Shader::bench_copy, cogstereo::vk::Reads::Texel, {}, iface.bindings, iface.pushBytes};
    for (const auto& sc : iface.spec) d.spec.push_back(sc.name == "PER_INVOCATION" ? perInvocation : sc.defaultBits);
    descs.push_back(d);
  }
  descs.push_back(descs[0]);  // asked for twice, made once
  const size_t before = registry.size();
  registry.createAll(descs, 3);
  CHECK(registry.size() == before + 6);
  for (const auto& d : descs) CHECK(registry.get(d).pipeline != VK_NULL_HANDLE);
  CHECK(registry.size() == before + 6);
  registry.createAll(descs, 3);  // all there already
  CHECK(registry.size() == before + 6);
}

TEST_CASE("nodes that prepare the same weights share one copy on the device") {
  // A loop unrolled into nodes, as IGEV's GRU iterations are: one weight constant, 6 convs.
  auto chain = [](int layers) {
    Graph g;
    TensorRef t = g.input("x", {1, 32, 12, 12});
    auto w = g.constant("w", randomTensor({32, 32, 3, 3}, 7, -0.1f, 0.1f));
    for (int i = 0; i < layers; ++i) t = g.conv2d(t, w, std::nullopt, {.padH = 1, .padW = 1}, {Activation::Tanh});
    g.output("y", t);
    return g;
  };
  Executor one(context(), chain(1)), six(context(), chain(6));
  CHECK(six.weightBytes() == one.weightBytes());
  const HostTensor in = randomTensor({1, 32, 12, 12}, 8);
  const Graph g = chain(6);
  const Comparison cmp =
      compare(six.run({{"x", in}}).at("y"), cogstereo::ops::referenceRun(g, {{"x", in}}).at("y"), {1e-4, 1e-4});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

TEST_CASE("a prepared blob named by a key is computed once for all the nodes that ask for it") {
  const Graph g = buildSampleGraph();  // the pool reads bindings from it; these kernels bind none
  int made = 0;
  const auto kernels = [&](const std::string& key) {
    cogstereo::ops::NodeKernels k;
    k.prepared.push_back({key, [&made] {
                            ++made;
                            return std::vector<float>(8, 1.0f);
                          }});
    return k;
  };
  cogstereo::graph::ConstantPool pool;
  for (int node = 0; node < 3; ++node) {
    cogstereo::ops::NodeKernels k = kernels("winograd:7:8:8");
    pool.add(g, node, k);
    CHECK(k.prepared.empty());
  }
  CHECK(made == 1);
  cogstereo::ops::NodeKernels other =
      kernels("winograd:9:8:8");  // another weight: computed, then kept once by its bits
  pool.add(g, 3, other);
  CHECK(made == 2);
  cogstereo::ops::NodeKernels table;
  table.prepared.push_back(cogstereo::ops::preparedValue({2.0f, 2.0f}));
  pool.add(g, 4, table);
  CHECK(pool.preparedBytes(0, 0) == 32);
  CHECK(pool.preparedBytes(4, 0) == 8);
  pool.layout(16, 1 << 20);
  CHECK(pool.bytes() == 32 + 16);  // the 8 ones once, the two twos padded to the alignment
}

TEST_CASE("weights spread over several segments when blocks are small give the same bits") {
  // Three 3x3 64->64 convs: 147 KiB of prepared weights each. With 256 KiB blocks every conv's
  // weights start a new segment of device memory.
  Graph g;
  TensorRef t = g.input("x", {1, 64, 12, 10});
  for (int i = 0; i < 3; ++i)
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({64, 64, 3, 3}, 60 + i, -0.1f, 0.1f)),
                 g.constant("b" + std::to_string(i), randomTensor({1, 64, 1, 1}, 70 + i)), {.padH = 1, .padW = 1},
                 {Activation::ReLU});
  g.output("y", t);
  const HostTensor x = randomTensor({1, 64, 12, 10}, 80);
  CompileOptions small;
  small.maxArenaBytes = 256 << 10;
  small.winograd = false;
  CompileOptions one = small;
  one.maxArenaBytes = 0;
  const HostTensor split = Executor(context(), g, small).run({{"x", x}}).at("y");
  CHECK(sameBits(split, Executor(context(), g, one).run({{"x", x}}).at("y")));
  const Comparison cmp = compare(split, cogstereo::ops::referenceRun(g, {{"x", x}}).at("y"), {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}
