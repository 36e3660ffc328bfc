// cogstereo bench: the statistics it reports, the op-family table, and `bench model` / `bench
// --compare` as a user runs them (a small IGEV, so the test takes seconds, not minutes).
#include <doctest/doctest.h>

#include <fstream>

#include "bench/report.hpp"
#include "bench/stats.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"
#include "weights/json.hpp"

using namespace clitest;
using testutil::errorOf;

TEST_CASE("a summary gives min, median, nearest-rank p90, max, mean and stddev, and warns on a wide spread") {
  const bench::Summary s = bench::summarize({5, 1, 4, 2, 3, 6, 7, 8, 9, 10});
  CHECK(s.count == 10);
  CHECK(s.min == 1);
  CHECK(s.median == 5.5);
  CHECK(s.p90 == 9);
  CHECK(s.max == 10);
  CHECK(s.mean == doctest::Approx(5.5));
  CHECK(s.stddev == doctest::Approx(2.8722813));
  CHECK(
      bench::spreadWarning(s, "latency").find("warning: latency spread 10.00x (min 1.000, max 10.000 over 10 runs)") ==
      0);
  CHECK(bench::spreadWarning(bench::summarize({100, 105, 109}), "latency").empty());
  CHECK(bench::summarize({3}).median == 3);
  CHECK(errorOf([] { bench::summarize({}); }) == "no measurements to summarise");
}

TEST_CASE("op families sum their nodes' time, work and bytes, slowest first") {
  const std::vector<NodeTiming> nodes = {
      {"a", "conv2d", 2.0, 1.0, 0.5}, {"b", "binary", 3.0, 0.0, 0.25}, {"c", "conv2d", 4.0, 2.0, 0.5}};
  const auto f = bench::familyTimes(nodes);
  REQUIRE(f.size() == 2);
  CHECK(f[0].op == "conv2d");
  CHECK(f[0].nodes == 2);
  CHECK(f[0].ms == 6.0);
  CHECK(f[0].gflop == 3.0);
  CHECK(f[0].gbytes == 1.0);
  CHECK(f[1].op == "binary");
}

TEST_CASE("cogstereo bench model writes its results as JSON and CSV, and --compare sets two runs side by side") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const fs::path a = tmp("bench_a.json"), b = tmp("bench_b.json"), csv = tmp("bench.csv");
  const std::string common =
      "bench model --weights '" + weights + "' --height 64 --width 96 --iters 2 --reps 3 --top 3";
  Run r = cli(common + " --json '" + a.string() + "' --csv '" + csv.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("latency over 3 runs: min ") != std::string::npos);
  CHECK(r.out.find("compile: ") != std::string::npos);
  CHECK(r.out.find("GPU time by op family") != std::string::npos);
  CHECK(r.out.find("3 slowest nodes:") != std::string::npos);
  const json::Value v = json::parse(slurp(a));
  CHECK(v.find("kind")->string == "cogstereo bench model");
  CHECK(v.find("commit")->string.size() >= 7);
  CHECK(v.find("settings")->find("iterations")->integer == 2);
  CHECK(v.find("latency_samples_ms")->array.size() == 3);
  const json::Value* latency = v.find("latency_ms");
  CHECK(latency->find("min")->number <= latency->find("median")->number);
  CHECK(latency->find("median")->number <= latency->find("max")->number);
  CHECK(v.find("memory_bytes")->find("weights")->number > 0);
  // Every node of the profiled run, its family's time the sum of its nodes'.
  double conv = 0, family = 0;
  for (const json::Value& n : v.find("nodes")->array)
    if (n.find("op")->string == "conv2d") conv += n.find("ms")->number;
  for (const json::Value& f : v.find("families")->array)
    if (f.find("op")->string == "conv2d") family = f.find("ms")->number;
  CHECK(conv > 0);
  CHECK(family == doctest::Approx(conv).epsilon(1e-4));
  CHECK(slurp(csv).rfind("node,op,ms,gflop,gbytes,gflops,gbps\n", 0) == 0);

  r = cli(common + " --json '" + b.string() + "' --winograd off");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  r = cli("bench --compare '" + a.string() + "' '" + b.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("[1] " + a.string() + ": igev-tiny @ ") != std::string::npos);
  CHECK(r.out.find("latency median ms") != std::string::npos);
  CHECK(r.out.find("weights MiB") != std::string::npos);
  CHECK(r.out.find("1.00x") != std::string::npos);  // the same weights on both sides
  CHECK(r.out.find("op conv2d ms") != std::string::npos);

  // Errors name the value.
  r = cli("bench --compare '" + a.string() + "' '" + csv.string() + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("'" + csv.string() + "' is not JSON: ") != std::string::npos);
  r = cli("bench --compare '" + a.string() + "'");
  CHECK(r.err.find("--compare needs two JSON files or more") != std::string::npos);
  r = cli("bench model --shared maybe");
  CHECK(r.code == 2);
  CHECK(r.err.find("--shared must be on or off, got 'maybe'") != std::string::npos);
  r = cli("bench model --model dav2-huge --height 64 --width 64");
  CHECK(r.code == 1);
  CHECK(r.err.find("dav2-huge") != std::string::npos);
  r = cli("bench frobnicate");
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown mode 'frobnicate' (expected model or --compare)") != std::string::npos);
  for (const fs::path& p : {a, b, csv, fs::path(weights)}) fs::remove(p);
}
