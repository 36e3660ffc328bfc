// reshape and depthToChannels against their references: copies, so bit for bit, with the
// padding lanes of the last channel texel zero.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

TEST_CASE("reshape turns an image into tokens and back, bit for bit") {
  const Shape image{2, 6, 5, 7}, tokens{2, 6, 1, 35};
  const HostTensor x = randomTensor(image, 3);
  Graph g;
  auto t = g.reshape(g.input("x", image), tokens, "to_tokens");
  g.output("tokens", t);
  g.output("back", g.reshape(t, image, "to_image"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"x", x}});
  CHECK(out.at("tokens").shape == tokens);
  CHECK(sameBits(out.at("tokens"), HostTensor(tokens, x.data)));
  CHECK(sameBits(out.at("back"), x));
}

TEST_CASE("depthToChannels reads a one-channel volume's depth as channels, bit for bit") {
  for (const int64_t depth : {int64_t{5}, int64_t{48}}) {
    CAPTURE(depth);
    Shape vol{2, 1, 3, 4};
    vol.d = depth;
    const HostTensor x = randomTensor(vol, 7);
    Graph g;
    auto y = g.depthToChannels(g.input("x", vol), "logits");
    g.output("y", y);
    g.output("probe", paddingProbe(g, y, "probe"));
    Executor exec(context(), g, poisoned());
    const auto out = exec.run({{"x", x}});
    CHECK(out.at("y").shape == Shape{2, depth, 3, 4});
    CHECK(sameBits(out.at("y"), cogstereo::ops::referenceDepthToChannels(x)));
    CHECK(allFinite(out.at("probe")));
  }
}

TEST_CASE("reshape and depthToChannels reject shapes they cannot take") {
  Graph g;
  auto x = g.input("x", {1, 4, 6, 8});
  CHECK_THROWS_WITH(g.reshape(x, {1, 4, 1, 47}, "view_a"),
                    "view_a: cannot view 1x4x6x8 as 1x4x1x47: N and C must stay and D x H x W keep its size");
  CHECK_THROWS_WITH(g.reshape(x, {1, 2, 1, 96}, "view_b"),
                    "view_b: cannot view 1x4x6x8 as 1x2x1x96: N and C must stay and D x H x W keep its size");
  Shape two{1, 2, 3, 3};
  two.d = 4;
  CHECK_THROWS_WITH(g.depthToChannels(g.input("v", two), "d2c"), "d2c: volume 1x2x4x3x3 must have one channel");
}
