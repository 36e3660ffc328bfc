// Token moves: their kernel cases (ops/tokens_cases.cpp: prependToken and tokensToImage with
// padding lanes), the round trip on DAv2's patch grid, and the builders' checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

TEST_CASE("prependToken matches the reference on its kernel cases") { checkKernelCases(OpKind::PrependToken); }

TEST_CASE("tokensToImage matches the reference on its kernel cases") { checkKernelCases(OpKind::TokensToImage); }

TEST_CASE("prependToken then tokensToImage gives the image back") {
  const Shape s{1, 10, 37, 49};  // DAv2's patch grid at 518x686
  const HostTensor image = randomTensor(s, 4);
  Graph g;
  auto tokens = g.prependToken(g.input("image", s), g.constant("cls", randomTensor({1, 10, 1, 1}, 5)));
  g.output("image", g.tokensToImage(tokens, 1, 37, 49));
  Executor exec(context(), g, poisoned());
  CHECK(sameBits(exec.run({{"image", image}}).at("image"), image));
}

TEST_CASE("token moves reject mismatched shapes with a clear message") {
  Graph g;
  auto image = g.input("image", {1, 6, 3, 5});
  CHECK_THROWS_WITH(g.prependToken(image, g.constant("cls", HostTensor({1, 5, 1, 1})), "cat"),
                    "cat: token 1x5x1x1, expected 1x6x1x1");
  auto tokens = g.input("tokens", {1, 6, 1, 16});
  CHECK_THROWS_WITH(g.tokensToImage(tokens, 1, 4, 4, "grid"), "grid: tokens 1x6x1x16 do not hold 1 + 4x4 tokens");
  CHECK_THROWS_WITH(g.tokensToImage(tokens, -1, 1, 17, "grid2"), "grid2: tokens 1x6x1x16 do not hold -1 + 1x17 tokens");
  CHECK_THROWS_WITH(g.tokensToImage(image, 0, 3, 5, "grid3"), "grid3: tokens 1x6x3x5 do not hold 0 + 3x5 tokens");
}
