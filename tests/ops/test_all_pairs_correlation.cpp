// All-pairs correlation (IGEV's unscaled bmm per row): its kernel cases
// (ops/all_pairs_correlation_cases.cpp) and the builder's and compiler's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("all-pairs correlation matches the reference on its kernel cases") {
  checkKernelCases(OpKind::AllPairsCorrelation);
}

TEST_CASE("all-pairs correlation rejects unequal features, and an output past one storage binding at compile") {
  Graph g;
  CHECK_THROWS_WITH(g.allPairsCorrelation(g.input("a", {1, 8, 4, 6}), g.input("b", {1, 8, 5, 6}), "corr_a"),
                    "corr_a: left 1x8x4x6 and right 1x8x5x6 must have the same shape");
  // {1, W, H, W} grows with W^2: 2048 wide is 16 MiB per row of H.
  const DeviceInfo& dev = context().device();
  const int64_t w = 2048, h = static_cast<int64_t>(dev.maxStorageBufferRange / (uint64_t{16} << 20)) + 1;
  Graph big;
  big.output("c", big.allPairsCorrelation(big.input("l", {1, 4, h, w}), big.input("r", {1, 4, h, w}), "corr_big"));
  try {
    Executor exec(context(), big);
    FAIL("compile accepted a correlation larger than maxStorageBufferRange");
  } catch (const Error& e) {
    const std::string msg = e.what();
    CAPTURE(msg);
    CHECK(msg.find("node 'corr_big' writes tensor 'corr_big:out'") != std::string::npos);
    CHECK(msg.find("(maxStorageBufferRange)") != std::string::npos);
  }
}
