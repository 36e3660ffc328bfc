// Concatenation along channels against the C++ reference: a copy, so bit for bit. Channel
// counts that are not multiples of 4 shift the later inputs' lanes across texels.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

void checkConcat(const std::vector<int64_t>& channels, int64_t n, int64_t h, int64_t w, int64_t depth = 1) {
  Graph g;
  std::vector<TensorRef> refs;
  std::vector<HostTensor> values;
  std::map<std::string, HostTensor> feeds;
  for (size_t k = 0; k < channels.size(); ++k) {
    const std::string name = "x" + std::to_string(k);
    Shape shape{n, channels[k], h, w};
    shape.d = depth;
    values.push_back(randomTensor(shape, static_cast<uint32_t>(k + 1)));
    refs.push_back(g.input(name, values.back().shape));
    feeds[name] = values.back();
  }
  auto y = g.concat(refs);
  g.output("y", y);
  if (depth == 1) g.output("probe", paddingProbe(g, y, "probe"));  // the probe is a conv2d: images only
  Executor exec(context(), g, poisoned());
  const auto out = exec.run(feeds);
  std::vector<const HostTensor*> parts;
  for (const HostTensor& v : values) parts.push_back(&v);
  CHECK(sameBits(out.at("y"), cogstereo::ops::referenceConcat(parts)));
  if (depth == 1) CHECK(allFinite(out.at("probe")));
}

}  // namespace

TEST_CASE("concat copies every input to its channel offset, bit for bit") {
  struct Case {
    std::vector<int64_t> channels;
    int64_t n, h, w;
  };
  const Case cases[] = {
      {{96, 96}, 1, 12, 16},             // IGEV neck: texel-aligned
      {{127, 1}, 2, 5, 7},               // motion encoder: cat[conv 127, disp]
      {{1, 1}, 1, 3, 3},                 // two lanes of one texel from two inputs
      {{3, 5, 2}, 2, 4, 6},              // every boundary unaligned
      {{128, 128, 128}, 1, 3, 4},        // GRU inputs
      {{2, 4, 1, 7}, 1, 1, 9},           // four inputs, 1-pixel high
      {{1, 2, 3, 4, 5, 6, 7}, 2, 2, 3},  // more inputs than the kernel binds: a chain
      {{6}, 1, 2, 2},                    // a single input is a copy
  };
  for (const Case& c : cases) {
    std::string name;
    for (int64_t ch : c.channels) name += std::to_string(ch) + " ";
    CAPTURE(name);
    checkConcat(c.channels, c.n, c.h, c.w);
  }
}

TEST_CASE("concat joins volumes along channels, as the hourglass does") {
  checkConcat({32, 32}, 1, 3, 4, 6);
  checkConcat({3, 6}, 2, 2, 3, 5);
}

TEST_CASE("concat rejects no inputs and mismatched N, H, W with a clear message") {
  Graph g;
  auto a = g.input("a", {1, 3, 4, 5});
  auto b = g.input("b", {1, 2, 4, 6});
  auto c = g.input("c", {2, 2, 4, 5});
  CHECK_THROWS_WITH(g.concat({}, "cat_a"), "cat_a: concat needs at least one input");
  CHECK_THROWS_WITH(g.concat({a, b}, "cat_b"),
                    "cat_b: input 1 is 1x2x4x6; every input must have input 0's N, H, W and depth (1x3x4x5)");
  CHECK_THROWS_WITH(g.concat({a, a, c}, "cat_c"),
                    "cat_c: input 2 is 2x2x4x5; every input must have input 0's N, H, W and depth (1x3x4x5)");
  CHECK(g.shape(g.concat({a, a, a})).c == 9);
}
