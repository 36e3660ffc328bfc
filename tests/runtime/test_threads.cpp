// What is thread-safe: several Executors on one Context, compiled and run from threads at once,
// give the bits each gives alone (the Context serialises queue submissions; pipelines, the
// allocator and the pipeline cache lock their own state).
#include <doctest/doctest.h>

#include <thread>

#include "test_util.hpp"

using namespace testutil;

namespace {

// A chain of convolutions, different per seed so the two executors run different graphs.
Graph chain(uint32_t seed) {
  Graph g;
  TensorRef t = g.input("x", {1, 16, 48, 48});
  for (int i = 0; i < 6; ++i)
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({16, 16, 3, 3}, seed * 10 + i, -0.2f, 0.2f)),
                 std::nullopt, {.padH = 1, .padW = 1}, {Activation::Tanh});
  g.output("y", t);
  return g;
}

}  // namespace

TEST_CASE("two Executors on one Context, compiled and run from two threads at once, give their solo bits") {
  const Graph graphs[2] = {chain(1), chain(2)};
  const HostTensor inputs[2] = {randomTensor({1, 16, 48, 48}, 5), randomTensor({1, 16, 48, 48}, 6)};
  HostTensor solo[2];
  for (int k = 0; k < 2; ++k) solo[k] = Executor(context(), graphs[k]).run({{"x", inputs[k]}}).at("y");

  constexpr int kRuns = 8;
  bool same[2] = {true, true};
  std::string errors[2];
  auto work = [&](int k) {
    try {
      Executor exec(context(), graphs[k]);  // compiles while the other thread compiles or runs
      for (int i = 0; i < kRuns; ++i) same[k] = same[k] && sameBits(exec.run({{"x", inputs[k]}}).at("y"), solo[k]);
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (int k = 0; k < 2; ++k) {
    CHECK_MESSAGE(errors[k].empty(), errors[k]);
    CHECK(same[k]);
  }
}
