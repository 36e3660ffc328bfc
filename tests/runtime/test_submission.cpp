// How a frame is submitted: command buffers cut by marks and by a time budget, long layers split
// into several dispatches, one timeline submission or fenced submissions per mark segment, and
// what a throwing progress callback leaves.
#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>

#include "graph/command_buffer_plan.hpp"
#include "test_util.hpp"

using namespace testutil;
using cogstereo::graph::CommandBufferSpan;
using cogstereo::graph::Step;

namespace {

// Eight 3x3 convolutions, with a mark after each of the first three pairs unless `marks` is false.
Graph chain(bool marks = true) {
  Graph g;
  TensorRef t = g.input("x", {1, 8, 12, 12});
  for (int i = 0; i < 8; ++i) {
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({8, 8, 3, 3}, 40 + i, -0.3f, 0.3f)), std::nullopt,
                 {.padH = 1, .padW = 1}, {Activation::Tanh}, "conv" + std::to_string(i));
    if (marks && i % 2 == 1 && i < 6) g.mark("step " + std::to_string(i / 2));
  }
  g.output("y", t);
  return g;
}

// The dispatches of chain()'s eight convolutions: a budget below every one of them gives each its
// own command buffer.
size_t dispatchCount(const Executor& exec) {
  size_t n = 0;
  for (int i = 0; i < 8; ++i) n += exec.shadersOf("conv" + std::to_string(i)).size();
  return n;
}

CompileOptions withBudget(std::optional<double> ms, DeviceProfile profile = DeviceProfile::None) {
  CompileOptions o = poisoned();
  o.commandBufferBudgetMs = ms;
  o.deviceProfile = profile;
  return o;
}

// Runs with a progress callback that checks the reports: labels in order, done counting up to
// the 4 mark segments.
HostTensor runReporting(Executor& exec, const HostTensor& in) {
  std::vector<std::string> seen;
  const auto out = exec.run({{"x", in}}, [&](const std::string& label, size_t done, size_t total) {
    CHECK(total == 4);
    CHECK(done == seen.size() + 1);
    seen.push_back(label);
  });
  CHECK(seen == std::vector<std::string>{"step 0", "step 1", "step 2"});
  return out.at("y");
}

Step stepOf(int node) {
  Step s;
  s.node = node;
  return s;
}

}  // namespace

TEST_CASE("command buffers are cut at every mark and where the next step would pass the budget") {
  // Nodes 0..3 at 1, 2, 3 and 4 GFLOP with no bytes, at 1 GFLOP per ms (1000 GFLOPS); node 2 has two steps
  // (chunks) of 1.5 ms each; node 3 alone passes the 3.5 ms budget. Marks after nodes 1 and 3.
  const std::vector<Step> steps{stepOf(0), stepOf(1), stepOf(2), stepOf(2), stepOf(3)};
  const std::vector<double> flops{1e9, 2e9, 3e9, 4e9}, bytes(4, 0.0);
  const auto spans = cogstereo::graph::planCommandBuffers(steps, {2, 4, 4}, flops, bytes, {1000.0, 1.0}, 3.5);
  REQUIRE(spans.size() == 4);
  const auto is = [](const CommandBufferSpan& s, size_t first, size_t end, size_t segment, bool ends, double ms) {
    return s.firstStep == first && s.endStep == end && s.segment == segment && s.endsSegment == ends &&
           s.estimatedMs == doctest::Approx(ms);
  };
  CHECK(is(spans[0], 0, 2, 0, true, 3.0));   // the mark cuts before the budget would
  CHECK(is(spans[1], 2, 4, 1, false, 3.0));  // both chunks of node 2 fit, node 3 does not
  CHECK(is(spans[2], 4, 5, 1, true, 4.0));   // over budget, alone
  CHECK(is(spans[3], 5, 5, 2, true, 0.0));   // a segment with nothing to dispatch still ends
  const auto unbounded = cogstereo::graph::planCommandBuffers(steps, {4}, flops, bytes, {1000.0, 1.0},
                                                              std::numeric_limits<double>::infinity());
  REQUIRE(unbounded.size() == 1);
  CHECK(is(unbounded[0], 0, 5, 0, true, 10.0));
}

TEST_CASE("marks cut a frame without changing its bits, and a mark needs a node before it") {
  const HostTensor in = randomTensor({1, 8, 12, 12}, 3);
  Executor marked(context(), chain(), poisoned());
  CHECK(sameBits(runReporting(marked, in), Executor(context(), chain(false), poisoned()).run({{"x", in}}).at("y")));

  Graph g;
  g.activation(g.input("x", {1, 1, 2, 2}), {Activation::ReLU});
  g.mark("first");
  CHECK_THROWS_WITH(g.mark("second"), "mark 'second': no node since mark 'first'");
}

TEST_CASE("a frame cut into one command buffer per dispatch reports the same progress and bits") {
  const HostTensor in = randomTensor({1, 8, 12, 12}, 4);
  Executor whole(context(), chain(), withBudget(std::nullopt));
  Executor cut(context(), chain(), withBudget(1e-9));
  CHECK(whole.submission().commandBuffers == 4);  // the CPU driver's budget is unbounded
  CHECK(cut.submission().commandBuffers == dispatchCount(cut));
  CHECK(dispatchCount(cut) > 8);  // several dispatches per convolution
  CHECK(cut.submission().budgetMs == 1e-9);
  for (const Executor* e : {&whole, &cut}) {
    CHECK(e->submission().timeline == context().device().timelineSemaphore);
    CHECK(e->submission().submits == (e->submission().timeline ? 1 : 4));
  }
  const HostTensor expected = runReporting(whole, in);
  CHECK(sameBits(runReporting(cut, in), expected));
  CHECK(sameBits(runReporting(cut, in), expected));  // the timeline's values go on rising
}

TEST_CASE("without timeline semaphores (the mobile profile) a frame is one fenced submission per mark") {
  const HostTensor in = randomTensor({1, 8, 12, 12}, 5);
  Executor whole(context(), chain(), withBudget(std::nullopt, DeviceProfile::Mobile));
  Executor cut(context(), chain(), withBudget(1e-9, DeviceProfile::Mobile));
  CHECK_FALSE(whole.submission().timeline);
  CHECK(whole.submission().submits == 4);
  CHECK(whole.submission().budgetMs == 100.0);  // the GPU budget: the profile is a GPU's
  CHECK(cut.submission().submits == 4);
  CHECK(cut.submission().commandBuffers == dispatchCount(cut));
  CHECK(dispatchCount(cut) > 8);
  const HostTensor expected = runReporting(whole, in);
  CHECK(sameBits(runReporting(cut, in), expected));
  CHECK(sameBits(runReporting(whole, in), expected));
}

TEST_CASE("a progress callback that throws leaves the executor idle and usable") {
  const HostTensor in = randomTensor({1, 8, 12, 12}, 6);
  for (const DeviceProfile profile : {DeviceProfile::None, DeviceProfile::Mobile}) {
    CAPTURE(static_cast<int>(profile));
    Executor exec(context(), chain(), withBudget(1e-9, profile));
    const HostTensor expected = exec.run({{"x", in}}).at("y");
    const auto stopAtSecond = [](const std::string& label, size_t, size_t) {
      if (label == "step 1") throw std::runtime_error("stopped by the caller");
    };
    CHECK_THROWS_WITH(exec.run({{"x", in}}, stopAtSecond), "stopped by the caller");
    CHECK(sameBits(exec.run({{"x", in}}).at("y"), expected));
  }
}

TEST_CASE("a command buffer budget that is not a positive time is refused") {
  for (const double ms : {0.0, -5.0, std::numeric_limits<double>::quiet_NaN()})
    CHECK_THROWS_WITH_AS(Executor(context(), chain(), withBudget(ms)), doctest::Contains("expected a positive time"),
                         cogstereo::Error);
}

TEST_CASE("a layer longer than the budget runs as several dispatches over its tiles, with the same bits") {
  // A linear layer over 4096 tokens (64 pixel tiles of 8 x 8 on lavapipe) and an attention over
  // 300 queries (3 blocks of 8 x 16); a budget far below either splits them as far as they go.
  Graph g;
  const TensorRef x = g.input("x", {1, 64, 1, 4096});
  g.output("y",
           g.conv2d(x, g.constant("w", randomTensor({64, 64, 1, 1}, 3, -0.2f, 0.2f)), std::nullopt, {}, {}, "linear"));
  const TensorRef qkv = g.input("qkv", {1, 192, 1, 300});
  g.output("a", g.attention(qkv, qkv, qkv, {.heads = 1, .dim = 64, .kOffset = 64, .vOffset = 128}, "attention"));
  const std::map<std::string, HostTensor> in{{"x", randomTensor({1, 64, 1, 4096}, 4)},
                                             {"qkv", randomTensor({1, 192, 1, 300}, 5)}};
  for (const DeviceProfile profile : {DeviceProfile::None, DeviceProfile::Mobile}) {
    CAPTURE(static_cast<int>(profile));
    Executor whole(context(), g, withBudget(std::nullopt, profile));
    Executor split(context(), g, withBudget(1e-4, profile));
    CHECK(whole.shadersOf("linear").size() == 1);
    CHECK(whole.shadersOf("attention").size() == 1);
    CHECK(split.shadersOf("linear").size() > 4);
    CHECK(split.shadersOf("attention").size() > 1);
    if (profile == DeviceProfile::None) {
      CHECK(split.shadersOf("linear").size() == 64);
      CHECK(split.shadersOf("attention").size() == 3);
    }
    const auto a = whole.run(in), b = split.run(in);
    CHECK(sameBits(a.at("y"), b.at("y")));
    CHECK(sameBits(a.at("a"), b.at("a")));
  }
}
