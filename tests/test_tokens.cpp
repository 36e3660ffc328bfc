// Token moves (prependToken, tokensToImage) against the C++ references: pure copies, so bit
// for bit, with channel counts that leave padding lanes.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

TEST_CASE("prependToken puts the token first and pixel (y, x) at token 1 + y * w + x") {
  for (const Shape s : {Shape{1, 6, 3, 5}, Shape{2, 384, 4, 7}, Shape{1, 1, 1, 1}}) {
    CAPTURE(s.str());
    const HostTensor image = randomTensor(s, 1), token = randomTensor({1, s.c, 1, 1}, 2);
    Graph g;
    auto t = g.prependToken(g.input("image", s), g.constant("cls", token));
    g.output("tokens", t);
    g.output("probe", paddingProbe(g, t, "probe"));
    Executor exec(context(), g, poisoned());
    const auto out = exec.run({{"image", image}});
    CHECK(sameBits(out.at("tokens"), cogstereo::ops::referencePrependToken(image, token)));
    CHECK(allFinite(out.at("probe")));
  }
}

TEST_CASE("tokensToImage drops the leading tokens and lays the rest out row-major") {
  for (int skip : {0, 1, 5}) {
    CAPTURE(skip);
    const Shape s{2, 7, 1, skip + 4 * 6};
    const HostTensor tokens = randomTensor(s, 3);
    Graph g;
    auto image = g.tokensToImage(g.input("tokens", s), skip, 4, 6);
    g.output("image", image);
    g.output("probe", paddingProbe(g, image, "probe"));
    Executor exec(context(), g, poisoned());
    const auto out = exec.run({{"tokens", tokens}});
    CHECK(sameBits(out.at("image"), cogstereo::ops::referenceTokensToImage(tokens, skip, 4, 6)));
    CHECK(allFinite(out.at("probe")));
  }
}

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
