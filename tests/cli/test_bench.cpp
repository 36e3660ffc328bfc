// cogstereo bench: the statistics it reports, the op-family and stage tables, node signatures,
// and `bench peaks` / `model` / `kernels` / `--compare` as a user runs them (a small IGEV, so the
// tests take seconds, not minutes).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <thread>

#include "bench/groups.hpp"
#include "bench/kernel_bench.hpp"
#include "bench/peaks.hpp"
#include "bench/report.hpp"
#include "bench/roofline.hpp"
#include "bench/stats.hpp"
#include "cli_util.hpp"
#include "graph/node_signature.hpp"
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
  CHECK(f[0].name == "conv2d");
  CHECK(f[0].nodes == 2);
  CHECK(f[0].ms == 6.0);
  CHECK(f[0].gflop == 3.0);
  CHECK(f[0].gbytes == 1.0);
  CHECK(f[1].name == "binary");
}

TEST_CASE("a node's stage comes from the name its builder gave it") {
  CHECK(bench::stageOf("igev", "left.feature.conv_stem") == "feature (MobileNetV2 + neck, L+R)");
  CHECK(bench::stageOf("igev", "cost_agg.conv1_up") == "cost_agg hourglass (3-D)");
  CHECK(bench::stageOf("igev", "iter3.gru08.convz") == "update: gru08");
  CHECK(bench::stageOf("igev", "iter0.geo_feat") == "update: geometry lookup");
  CHECK(bench::stageOf("cogstereo", "dav2.pretrained.blocks.3.attn") == "CogStereo: DAv2 features (left)");
  CHECK(bench::stageOf("dav2", "pretrained.blocks.3.attn") == "DINOv2 encoder");
  CHECK(bench::stageOf("dav2", "depth_head.scratch.output_conv1") == "DPT head");
  const std::vector<NodeTiming> nodes = {{"iter0.gru08.convz", "conv2d", 1.0, 0.1, 0.1},
                                         {"iter1.gru08.convz", "conv2d", 2.0, 0.1, 0.1},
                                         {"cnet.conv", "conv2d", 2.5, 0.1, 0.1}};
  const auto stages = bench::stageTimes("igev", nodes);
  REQUIRE(stages.size() == 2);
  CHECK(stages[0].name == "update: gru08");
  CHECK(stages[0].nodes == 2);
  CHECK(stages[0].ms == 3.0);
  CHECK(stages[1].name == "cnet context encoder");
}

TEST_CASE("a node's signature gives its tensors' shapes and the attributes that change its work") {
  Graph g;
  const TensorRef x = g.input("x", {1, 8, 16, 20});
  const TensorRef w = g.constant("w", HostTensor(Shape{16, 4, 3, 3}, 0.5f));
  const TensorRef y =
      g.conv2d(x, w, std::nullopt, {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1, .groups = 2}, {Activation::ReLU});
  g.output("y", g.add(y, y));
  CHECK(graph::nodeSignature(g, 0) == "1x8x16x20, 16x4x3x3 -> 1x16x8x10 stride 2x2 pad 1x1 groups 2");
  CHECK(graph::nodeSignature(g, 1) == "1x16x8x10, 1x16x8x10 -> 1x16x8x10 add");
}

TEST_CASE("cogstereo bench model writes its results as JSON and CSV, and --compare sets two runs side by side") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const fs::path a = tmp("bench_a.json"), b = tmp("bench_b.json"), csv = tmp("bench.csv"), svg = tmp("roofline.svg");
  // One run with everything on (each run compiles cold and warm: 12 s of CI per run), and
  // --compare set beside a copy of it.
  const std::string common =
      "bench model --weights '" + weights + "' --height 64 --width 96 --iters 2 --reps 3 --top 3";
  Run r = cli(common + " --json '" + a.string() + "' --csv '" + csv.string() + "' --plot '" + svg.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("latency over 3 runs: min ") != std::string::npos);
  CHECK(r.out.find("compile: ") != std::string::npos);
  CHECK(r.out.find("  cold, ms: weights file, graph ") != std::string::npos);
  CHECK(r.out.find("  warm, ms: weights file, graph ") != std::string::npos);
  CHECK(r.out.find("; plan kernels, prepare weights ") != std::string::npos);
  CHECK(r.out.find("GPU time by op family") != std::string::npos);
  CHECK(r.out.find("3 slowest nodes:") != std::string::npos);
  CHECK(r.out.find("submission: 1 vkQueueSubmit per frame (timeline semaphore), ") != std::string::npos);
  const json::Value v = json::parse(slurp(a));
  // One submission of a command buffer per mark (the iterations and the stages before them), no
  // budget on a CPU driver.
  const json::Value* submission = v.find("submission");
  CHECK(submission->find("submits")->integer == 1);
  CHECK(submission->find("timeline")->boolean);
  CHECK(submission->find("command_buffers")->integer > 2);
  CHECK(submission->find("budget_ms")->type == json::Value::Type::Null);
  CHECK(v.find("settings")->find("command_buffer_ms")->string == "auto");
  CHECK(v.find("settings")->find("warmup_helpers")->string == "auto");
  CHECK(v.find("kind")->string == "cogstereo bench model");
  CHECK(v.find("commit")->string.size() >= 7);
  CHECK(v.find("settings")->find("iterations")->integer == 2);
  CHECK(v.find("latency_samples_ms")->array.size() == 3);
  const json::Value* latency = v.find("latency_ms");
  CHECK(latency->find("min")->number <= latency->find("median")->number);
  CHECK(latency->find("median")->number <= latency->find("max")->number);
  CHECK(v.find("memory_bytes")->find("weights")->number > 0);
  // Each compile's stages, in order, add up to it.
  const json::Value* compile = v.find("compile_ms");
  CHECK(compile->find("pipelines")->integer > 10);
  // On lavapipe the cold compile's first dispatch compiles, which opens a helper device on each
  // host thread but one (graph/compile_ahead.hpp).
  for (const char* which : {"cold_pipelines", "warm_pipelines"}) {
    CAPTURE(which);
    const std::vector<json::Value>& pipelines = compile->find(which)->array;
    CHECK(static_cast<long long>(pipelines.size()) == compile->find("pipelines")->integer);
    for (const json::Value& p : pipelines) CHECK(p.find("create_ms")->number > 0);
  }
  CHECK(r.out.find("  cold, the 3 costliest pipelines (ms: create + first dispatch):") != std::string::npos);
  const json::Value* coldHelpers = compile->find("cold_warmup_helpers");
  CHECK(coldHelpers->find("pipelines")->integer <= compile->find("pipelines")->integer);
  CHECK(coldHelpers->find("failure")->string.empty());
  // The warm-up dispatches run on lavapipe alone: other drivers compile at pipeline creation.
  const bool lavapipe = v.find("driver")->string.rfind("llvmpipe", 0) == 0;
  for (const char* which : {"cold_warmup_dispatched", "warm_warmup_dispatched"})
    CHECK(compile->find(which)->boolean == lavapipe);
  CHECK((r.out.find(" (no warm-up dispatches: the driver compiles at pipeline creation)") == std::string::npos) ==
        lavapipe);
  if (lavapipe && std::thread::hardware_concurrency() >= 2) {
    CHECK(coldHelpers->find("devices")->integer == std::thread::hardware_concurrency() - 1);
    CHECK(r.out.find(" (warm-up helpers: " + std::to_string(std::thread::hardware_concurrency() - 1) + " device") !=
          std::string::npos);
  }
  for (const char* which : {"cold", "warm"}) {
    CAPTURE(which);
    std::vector<std::string> stageNames;
    double stagesMs = 0;
    for (const json::Value& st : compile->find(std::string(which) + "_stages")->array) {
      stageNames.push_back(st.find("stage")->string);
      CHECK(st.find("ms")->number >= 0);
      stagesMs += st.find("ms")->number;
    }
    CHECK(stageNames == std::vector<std::string>{"weights file, graph", "plan kernels, prepare weights",
                                                 "precision, read paths, binding limits", "device memory",
                                                 "weight upload", "pipelines", "descriptor sets", "warm-up dispatches",
                                                 "recording"});
    CHECK(stagesMs == doctest::Approx(compile->find(which)->number).epsilon(1e-3));
  }
  // Every node of the profiled run, its family's time the sum of its nodes'.
  double conv = 0, family = 0;
  for (const json::Value& n : v.find("nodes")->array)
    if (n.find("op")->string == "conv2d") conv += n.find("ms")->number;
  for (const json::Value& f : v.find("families")->array)
    if (f.find("op")->string == "conv2d") family = f.find("ms")->number;
  CHECK(conv > 0);
  CHECK(family == doctest::Approx(conv).epsilon(1e-4));
  CHECK(slurp(csv).rfind("node,op,signature,ms,gflop,gbytes,gflops,gbps\n", 0) == 0);

  // With the roofline (--plot implies it): the peaks are measured too, each family gets its
  // share, and the plot is drawn.
  CHECK(r.out.find("roofline: min(") != std::string::npos);
  CHECK(v.find("peaks")->find("fp32_gflops")->find("median")->number > 0);
  CHECK(v.find("families")->array.at(0).find("roofline_fraction") != nullptr);
  CHECK(slurp(svg).find("<circle") != std::string::npos);
  fs::remove(svg);
  fs::copy_file(a, b, fs::copy_options::overwrite_existing);
  r = cli("bench --compare '" + a.string() + "' '" + b.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("[1] " + a.string() + ": igev-tiny @ ") != std::string::npos);
  CHECK(r.out.find("latency median ms") != std::string::npos);
  CHECK(r.out.find("weights MiB") != std::string::npos);
  // The same network on both sides: the same weights, to the byte.
  const size_t weightsRow = r.out.find("weights MiB");
  REQUIRE(weightsRow != std::string::npos);
  CHECK(r.out.substr(weightsRow, r.out.find('\n', weightsRow) - weightsRow).find("1.00x") != std::string::npos);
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
  r = cli("bench model --command-buffer-ms -3");
  CHECK(r.code == 2);
  CHECK(r.err.find("--command-buffer-ms must be a positive time, got -3") != std::string::npos);
  r = cli("bench model --model dav2-huge --height 64 --width 64");
  CHECK(r.code == 1);
  CHECK(r.err.find("dav2-huge") != std::string::npos);
  r = cli("bench frobnicate");
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown mode 'frobnicate' (expected peaks, model, kernels, soak or --compare)") !=
        std::string::npos);
  for (const fs::path& p : {a, b, csv, fs::path(weights)}) fs::remove(p);
}

TEST_CASE("the roofline bound is the bandwidth roof below the ridge point and the fp32 peak above it") {
  const bench::Roofline roof{100.0, 10.0};  // ridge at 10 flop/B
  CHECK(roof.boundGflops(1.0) == 10.0);
  CHECK(roof.boundGflops(10.0) == 100.0);
  CHECK(roof.boundGflops(1000.0) == 100.0);
  // 1 GFLOP over 0.5 GB (2 flop/B, bound 20 GFLOPS) in 100 ms: 10 GFLOPS, half the roof.
  CHECK(roof.fraction(1.0, 0.5, 100.0) == doctest::Approx(0.5));
  CHECK(roof.fraction(0.0, 0.5, 100.0) == 0.0);  // a copy: no work to put under a roof
  const std::vector<NodeTiming> nodes = {{"conv", "conv2d", 10.0, 1.0, 0.01}, {"copy", "concat", 1.0, 0.0, 0.01}};
  const std::string svg = bench::rooflineSvg(roof, nodes, bench::familyTimes(nodes), "a <title>");
  CHECK(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  CHECK(svg.find("a &lt;title&gt;") != std::string::npos);
  CHECK(svg.find("fp32 peak 100.0 GFLOPS") != std::string::npos);
  CHECK(svg.find("10.0 GB/s") != std::string::npos);
  // One point (the copy has no flops), and both families as bars.
  size_t circles = 0;
  for (size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  CHECK(circles == 1);
  CHECK(svg.find(">conv2d</text>") != std::string::npos);
  CHECK(svg.find(">concat</text>") != std::string::npos);
  CHECK(svg.substr(svg.size() - 7) == "</svg>\n");
}

TEST_CASE("cogstereo bench peaks measures the device's FLOPS, bandwidths and latencies, and writes them as JSON") {
  const fs::path out = tmp("peaks.json");
  const Run r = cli("bench peaks --reps 2 --json '" + out.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("fp32 multiply-add") != std::string::npos);
  CHECK(r.out.find("submit to fence, empty") != std::string::npos);
  const json::Value v = json::parse(slurp(out));
  CHECK(v.find("kind")->string == "cogstereo bench peaks");
  for (const char* key : {"fp32_gflops", "copy_gbps", "read_gbps", "upload_gbps", "download_gbps", "empty_dispatch_us",
                          "submit_to_fence_us"}) {
    CAPTURE(key);
    REQUIRE(v.find(key) != nullptr);
    CHECK(v.find(key)->find("count")->integer == 2);
    CHECK(v.find(key)->find("median")->number > 0);
  }
  // fp16 is measured where the device has it (lavapipe), and said to be missing where not (SwiftShader).
  const json::Value* fp16 = v.find("fp16_gflops");
  REQUIRE(fp16 != nullptr);
  if (testutil::context().device().shaderFloat16) {
    CHECK(fp16->find("median")->number > 0);
    CHECK(r.out.find("fp16 multiply-add") != std::string::npos);
  } else {
    CHECK(fp16->type == json::Value::Type::Null);
    CHECK(v.find("fp16_missing")->string == "the device has no fp16 arithmetic (shaderFloat16)");
  }
  fs::remove(out);
}

TEST_CASE("cogstereo bench model --ab alternates two builds of the network and gives their ratio pair by pair") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const fs::path out = tmp("ab.json");
  const std::string common = "bench model --weights '" + weights + "' --height 64 --width 96 --iters 1 --reps 3";
  Run r = cli(common + " --ab winograd --json '" + out.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("winograd on (A) against off (B), alternated over 3 pairs") != std::string::npos);
  CHECK(r.out.find("B / A, pair by pair: median ") != std::string::npos);
  const json::Value v = json::parse(slurp(out));
  CHECK(v.find("kind")->string == "cogstereo bench model ab");
  const auto& a = v.find("a_samples_ms")->array;
  const auto& b = v.find("b_samples_ms")->array;
  REQUIRE(a.size() == 3);
  REQUIRE(b.size() == 3);
  // The ratio summary is of the pairs' ratios, not of the two medians.
  std::vector<double> ratios;
  for (size_t i = 0; i < 3; ++i) ratios.push_back(b[i].number / a[i].number);
  std::sort(ratios.begin(), ratios.end());
  CHECK(v.find("b_over_a")->find("median")->number == doctest::Approx(ratios[1]).epsilon(1e-4));
  r = cli(common + " --ab colour");
  CHECK(r.code == 1);
  CHECK(r.err.find("A/B switch 'colour' is not one of winograd, shared, subgroup, fp16") != std::string::npos);
  r = cli(common + " --ab shared --shared on");
  CHECK(r.code == 2);
  CHECK(r.err.find("--ab shared runs two builds: --shared does not apply") != std::string::npos);
  fs::remove(out);
  fs::remove(weights);
}

TEST_CASE(
    "the peak kernels compute what their CPU references do: bench_copy copies and sums, bench_fma runs its chains") {
  // Halves: the sums are exact in any order.
  const uint32_t groups = 3, perInvocation = 4, invocations = groups * 64;
  std::vector<float> input(4 * (invocations * perInvocation - 37));  // a partial last step
  for (size_t i = 0; i < input.size(); ++i) input[i] = 0.5f * static_cast<float>(static_cast<int>(i % 9) - 4);
  const std::vector<float> copied = bench::benchCopyOutput(testutil::context(), input, true, perInvocation, groups);
  CHECK(std::equal(input.begin(), input.end(), copied.begin()));
  const std::vector<float> sums = bench::benchCopyOutput(testutil::context(), input, false, perInvocation, groups);
  const size_t texels = input.size() / 4;
  for (size_t inv = 0; inv < invocations; ++inv)
    for (size_t lane = 0; lane < 4; ++lane) {
      float want = 0.0f;
      for (size_t k = 0; k < perInvocation && inv + k * invocations < texels; ++k)
        want += input[4 * (inv + k * invocations) + lane];
      CHECK_MESSAGE(sums[4 * inv + lane] == want, "invocation " << inv << " lane " << lane);
    }

  // Vulkan lets fma() round once or twice (SPIR-V OpFma's precision is that of a * b + c); lavapipe and
  // SwiftShader both round twice. Each output must be one of the two chains' results, bit for bit.
  const uint32_t iterations = 50;
  const std::vector<float> fma = bench::benchFmaOutput(testutil::context(), 2, iterations);
  const auto chains = [&](uint32_t invocation, bool fused) {
    const float base = 0.0f + static_cast<float>(invocation) * 1e-7f;
    float a[8] = {base, base + 0.1f, base + 0.2f, base + 0.3f, base + 0.4f, base + 0.5f, base + 0.6f, base + 0.7f};
    for (uint32_t k = 0; k < iterations; ++k)
      for (float& v : a) {
        const float product = v * 0.999f;  // the tests build with -ffp-contract=off: rounded here
        v = fused ? std::fma(v, 0.999f, 0.001f) : product + 0.001f;
      }
    return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
  };
  for (uint32_t i = 0; i < 2 * 64; ++i) {
    const float once = chains(i, true), twice = chains(i, false);
    for (int lane = 0; lane < 4; ++lane) {
      const float got = fma[4 * i + lane];
      CHECK_MESSAGE((got == once || got == twice),
                    "invocation " << i << ": " << got << ", fused " << once << ", rounded twice " << twice);
    }
  }
}

namespace {

// x rounded to fp16's 11 significant bits, to nearest even (x normal in fp16's range).
float toHalf(float x) {
  int e = 0;
  std::frexp(x, &e);  // x = m 2^e, 0.5 <= |m| < 1
  return std::ldexp(std::nearbyint(std::ldexp(x, 11 - e)), e - 11);
}

}  // namespace

TEST_CASE("bench_fma16 runs bench_fma's chains in fp16, where the device has fp16 arithmetic") {
  const std::string why = bench::fp16Unavailable(testutil::context());
  if (!why.empty()) {
    // SwiftShader: no shaderFloat16. The peak says why, and the kernel is refused.
    CHECK(errorOf([] { bench::benchFmaOutput(testutil::context(), 1, 4, true); }) == why);
    return;
  }
  // A few rounds, while the chains still differ from their fixed point 1; an fp16 add or multiply
  // may be rounded from an exact or an fp32 result, so each output is held to 4 fp16 ulps of the
  // chain rounded after every operation.
  const uint32_t iterations = 3;
  const std::vector<float> fma = bench::benchFmaOutput(testutil::context(), 1, iterations, true);
  for (uint32_t i = 0; i < 64; ++i) {
    const float base = toHalf(static_cast<float>(i) * 1e-3f);
    float a[8];
    for (int c = 0; c < 8; ++c) a[c] = c ? toHalf(base + toHalf(0.1f * static_cast<float>(c))) : base;
    for (uint32_t k = 0; k < iterations; ++k)
      for (float& v : a) v = toHalf(toHalf(v * 0.875f) + 0.125f);
    const float want = toHalf(
        toHalf(toHalf(toHalf(a[0] + a[1]) + toHalf(a[2] + a[3])) + toHalf(toHalf(a[4] + a[5]) + toHalf(a[6] + a[7]))));
    for (int lane = 0; lane < 4; ++lane)
      CHECK_MESSAGE(std::abs(fma[4 * i + lane] - want) <= 4 * std::ldexp(1.0f, -10) * want,
                    "invocation " << i << ": " << fma[4 * i + lane] << ", want " << want);
  }
}

TEST_CASE("a kernel's shaders are listed in dispatch order, a node's repeated chunks once with their count") {
  CHECK(bench::shaderList({"conv_gemm"}) == "conv_gemm");
  CHECK(bench::shaderList({"winograd_input", "gemm_subgroup", "winograd_output"}) ==
        "winograd_input+gemm_subgroup+winograd_output");
  CHECK(bench::shaderList({"a", "b", "a", "b", "a", "b"}) == "3x(a+b)");
  CHECK(bench::shaderList({"copy", "copy"}) == "2x(copy)");
  CHECK(bench::shaderList({"a", "b", "a"}) == "a+b+a");
  CHECK(bench::shaderList({}).empty());
}

TEST_CASE("cogstereo bench kernels times every unique kernel shape of a network under the roofline") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const fs::path json = tmp("kernels.json"), csv = tmp("kernels.csv"), svg = tmp("kernels.svg");
  const std::string common = "bench kernels --weights '" + weights + "' --height 64 --width 96 --iters 2 --reps 2";
  Run r = cli(common + " --top 5 --json '" + json.string() + "' --csv '" + csv.string() + "' --plot '" + svg.string() +
              "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("kernels of igev-tiny on ") != std::string::npos);
  CHECK(r.out.find("fp32 multiply-add") != std::string::npos);
  CHECK(r.out.find("more; --top N shows more)") != std::string::npos);
  const json::Value v = json::parse(slurp(json));
  CHECK(v.find("kind")->string == "cogstereo bench kernels");
  CHECK(v.find("settings")->find("iterations")->integer == 2);
  const auto& kernels = v.find("kernels")->array;
  REQUIRE(kernels.size() > 5);
  // Two iterations run the same update-loop kernels: some shapes are called more than once, and
  // every (op, shaders, signature) is listed once, most total time first.
  std::set<std::string> seen;
  double previousTotal = 1e300;
  int repeated = 0, withWork = 0;
  for (const json::Value& k : kernels) {
    const std::string key = k.find("op")->string + "|" + k.find("shaders")->string + "|" + k.find("signature")->string;
    CAPTURE(key);
    CHECK(seen.insert(key).second);
    CHECK(k.find("signature")->string.find(" -> ") != std::string::npos);
    const double total = k.find("total_ms")->number;
    CHECK(total <= previousTotal);
    previousTotal = total;
    const int calls = static_cast<int>(k.find("calls")->integer);
    repeated += calls > 1;
    const json::Value& perCall = *k.find("ms_per_call");
    CHECK(perCall.find("count")->integer == calls);
    CHECK(total >= perCall.find("min")->number * calls * 0.999);
    CHECK(total <= perCall.find("max")->number * calls * 1.001);
    withWork += k.find("gflop")->number > 0 && k.find("gbytes")->number > 0 && perCall.find("median")->number > 0;
  }
  CHECK(repeated > 0);
  CHECK(slurp(csv).rfind("op,shaders,signature,models,calls,", 0) == 0);
  // One point per kernel shape that does work.
  const std::string picture = slurp(svg);
  size_t circles = 0;
  for (size_t at = picture.find("<circle"); at != std::string::npos; at = picture.find("<circle", at + 1)) ++circles;
  CHECK(circles == static_cast<size_t>(withWork));

  // --filter keeps the kernels whose op or shaders name it.
  r = cli(common + " --filter conv_gemm --json '" + json.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json::Value filtered = json::parse(slurp(json));
  REQUIRE(!filtered.find("kernels")->array.empty());
  for (const json::Value& k : filtered.find("kernels")->array)
    CHECK(k.find("shaders")->string.find("conv_gemm") != std::string::npos);

  r = cli(common + " --filter frobnicate");
  CHECK(r.code == 1);
  CHECK(r.err.find("no kernel's op or shader names contain 'frobnicate'") != std::string::npos);
  r = cli("bench kernels --weights '" + weights + "' --model igev");
  CHECK(r.code == 2);
  CHECK(r.err.find("--weights and --model name two networks: give one") != std::string::npos);
  r = cli("bench kernels --model igev,,dav2-vits");
  CHECK(r.code == 2);
  CHECK(r.err.find("--model 'igev,,dav2-vits' has an empty name") != std::string::npos);
  for (const fs::path& p : {json, csv, svg, fs::path(weights)}) fs::remove(p);
}

TEST_CASE("cogstereo bench --compare sets peaks side by side and refuses files of two kinds") {
  const fs::path a = tmp("peaks_a.json"), b = tmp("peaks_b.json"), csv = tmp("peaks.csv");
  Run r = cli("bench peaks --reps 1 --json '" + a.string() + "' --csv '" + csv.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(slurp(csv).rfind("device,driver,figure,unit,count,min,median,p90,max,mean,stddev\n", 0) == 0);
  CHECK(slurp(csv).find(",fp32 multiply-add,GFLOPS,1,") != std::string::npos);
  fs::copy_file(a, b, fs::copy_options::overwrite_existing);
  r = cli("bench --compare '" + a.string() + "' '" + b.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const size_t row = r.out.find("peak fp32 GFLOPS");
  REQUIRE(row != std::string::npos);
  CHECK(r.out.substr(row, r.out.find('\n', row) - row).find("1.00x") != std::string::npos);
  // Another kind beside them is refused, naming both.
  const fs::path other = tmp("other.json");
  {
    std::ofstream f(other);
    f << "{\"kind\": \"cogstereo bench model ab\"}";
  }
  r = cli("bench --compare '" + a.string() + "' '" + other.string() + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("is cogstereo bench model ab JSON, '" + a.string() + "' cogstereo bench peaks") !=
        std::string::npos);
  for (const fs::path& p : {a, b, csv, other}) fs::remove(p);
}

TEST_CASE("cogstereo bench soak reports memory at each phase and the runs' bits") {
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const Run r = cli("bench soak --weights '" + weights + "' --height 48 --width 64 --runs 5 --cycles 2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("soak: igev-tiny on ") != std::string::npos);
  CHECK(r.out.find("5 runs on one executor") != std::string::npos);
  CHECK(r.out.find("2 compile/run/destroy cycles") != std::string::npos);
  for (const char* row : {"start ", "compiled ", "after runs ", "after 1 cycle ", "after cycles "})
    CHECK(r.out.find(std::string("\n") + row) != std::string::npos);
  CHECK(r.out.find("outputs differing from the first run's bits: 0 of 7") != std::string::npos);
  fs::remove(weights);
}
