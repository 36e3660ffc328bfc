// IGEV's stereo ops against the PyTorch reference's tensors (tests/data/igev-tiny_64x96,
// weights/reference/igev.py): each op fed the reference's own inputs, so a mismatch is the op's.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

namespace {

const WeightStore& golden() {
  static const WeightStore store(std::string(COGSTEREO_TEST_DATA) + "/igev-tiny_64x96.safetensors");
  return store;
}

HostTensor stage(const std::string& name) {
  const WeightInfo* info = golden().find("stage." + name);
  REQUIRE_MESSAGE(info != nullptr, name);
  const std::vector<int64_t>& d = info->shape;
  Shape s;
  if (d.size() == 5)
    s = {d[0], d[1], d[3], d[4], d[2]};
  else
    s = {d[0], d[1], d[2], d[3]};
  return golden().hostTensor("stage." + name, d, s);
}

// |ours - ref| <= relOfRange * max |ref|; reports the max abs error.
void checkAgainst(const std::string& name, const HostTensor& ours, const HostTensor& ref, double relOfRange) {
  double range = 0;
  for (float v : ref.data) range = std::max(range, double(std::fabs(v)));
  const Comparison c = compare(ours, ref, {relOfRange * range, 0.0});
  MESSAGE(name << ": max abs error " << c.maxAbs << " (range " << range << ")");
  CHECK_MESSAGE(c.violations == 0, name << ": " << c.str());
}

}  // namespace

TEST_CASE("gwc volume of the reference's matching features equals its gwc_volume") {
  const HostTensor l = stage("match_left"), r = stage("match_right"), want = stage("gwc_volume");
  Graph g;
  g.output("v", g.gwcVolume(g.input("l", l.shape), g.input("r", r.shape), 8, static_cast<int>(want.shape.d)));
  Executor exec(context(), g, poisoned());
  checkAgainst("gwc_volume", exec.run({{"l", l}, {"r", r}}).at("v"), want, 1e-6);
}

TEST_CASE("disparity regression of the reference's cost logits equals its init_disp") {
  const HostTensor squeezed = stage("cost_logits"), want = stage("init_disp");
  Shape s{squeezed.shape.n, 1, squeezed.shape.h, squeezed.shape.w};
  s.d = squeezed.shape.c;
  Graph g;
  g.output("d", g.disparityRegression(g.input("logits", s)));
  Executor exec(context(), g, poisoned());
  checkAgainst("init_disp", exec.run({{"logits", HostTensor(s, squeezed.data)}}).at("d"), want, 1e-5);
}

TEST_CASE("all-pairs correlation of the reference's matching features equals its all_pairs_corr") {
  const HostTensor l = stage("match_left"), r = stage("match_right");
  const HostTensor bhxx = stage("all_pairs_corr");  // (b, h, x1, x2)
  const Shape s = l.shape;
  HostTensor want({s.n, s.w, s.h, s.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x1 = 0; x1 < s.w; ++x1)
        for (int64_t x2 = 0; x2 < s.w; ++x2) want.at(n, x2, y, x1) = bhxx.at(n, y, x1, x2);
  Graph g;
  g.output("c", g.allPairsCorrelation(g.input("l", s), g.input("r", s)));
  Executor exec(context(), g, poisoned());
  checkAgainst("all_pairs_corr", exec.run({{"l", l}, {"r", r}}).at("c"), want, 1e-6);
}

TEST_CASE("geometry lookup of the reference's geo volume, correlation and init_disp equals its geo_feat_0") {
  const HostTensor geo = stage("geo_volume"), disp = stage("init_disp"), bhxx = stage("all_pairs_corr");
  const Shape s{geo.shape.n, geo.shape.w, geo.shape.h, geo.shape.w};
  HostTensor corr(s);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x1 = 0; x1 < s.w; ++x1)
        for (int64_t x2 = 0; x2 < s.w; ++x2) corr.at(n, x2, y, x1) = bhxx.at(n, y, x1, x2);
  Graph g;
  g.output("f", g.geometryLookup(g.input("geo", geo.shape), g.input("corr", s), g.input("disp", disp.shape), 2, 2));
  Executor exec(context(), g, poisoned());
  checkAgainst("geo_feat_0", exec.run({{"geo", geo}, {"corr", corr}, {"disp", disp}}).at("f"), stage("geo_feat_0"),
               1e-6);
}
