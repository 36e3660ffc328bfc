// Kernel benchmark: GFLOPS from GPU timestamps for the GEMM shapes of a ViT-S block, the
// 3x3 convolution that dominates IGEV and the transposed convolutions of DAv2 and IGEV, each a
// one-node graph. The time of an empty dispatch, measured the same way in the same run, is
// reported beside them (uVkCompute's practice).
//   cogstereo-bench-kernels [--device N|NAME] [--reps N] [--shared on|off]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "cogstereo/cogstereo.hpp"

using namespace cogstereo;

namespace {

struct Case {
  const char* name;
  Shape input, weight;
  Conv2dParams params;
};

struct TransposedCase {
  const char* name;
  Shape input, weight;  // weight {Cin, Cout, KH, KW}
  ConvTranspose2dParams params;
};

HostTensor random(Shape s, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

double medianNodeMs(Executor& exec, const HostTensor& input, int reps) {
  std::vector<double> ms;
  for (int r = 0; r < reps; ++r) {
    exec.run({{"x", input}});
    ms.push_back(exec.lastTimings().at(0).ms);
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// One row of the table: the graph's single node, timed.
void report(Context& ctx, const Graph& g, const CompileOptions& options, const char* name, const HostTensor& input,
            int reps) {
  Executor exec(ctx, g, options);
  const double ms = medianNodeMs(exec, input, reps);
  const double gflop = exec.lastTimings().at(0).gflop;
  std::printf("%-34s %10.3f %10.3f %10.1f\n", name, gflop, ms, gflop / (ms * 1e-3));
}

}  // namespace

int main(int argc, char** argv) {
  ContextOptions ctxOptions;
  CompileOptions options;
  options.profile = true;
  int reps = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--device" && i + 1 < argc) ctxOptions.device = argv[++i];
    else if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--shared" && i + 1 < argc) options.useSharedMemory = std::string(argv[++i]) == "on";
    else {
      std::fprintf(stderr, "usage: %s [--device N|NAME] [--reps N] [--shared on|off]\n", argv[0]);
      return 2;
    }
  }
  try {
    Context ctx(ctxOptions);
    if (!ctx.device().timestamps) {
      std::fprintf(stderr, "device '%s' has no timestamp queries; cannot benchmark\n", ctx.device().name.c_str());
      return 1;
    }
    std::printf("device: %s, shared memory kernels: %s, median of %d runs\n", ctx.device().name.c_str(),
                options.useSharedMemory.value_or(ctx.device().preferSharedMemory()) ? "on" : "off", reps);
    std::mt19937 rng(1);

    {  // the fixed cost of one dispatch: a single-texel elementwise node
      Graph g;
      g.output("y", g.activation(g.input("x", {1, 4, 1, 1}), {Activation::ReLU}));
      Executor exec(ctx, g, options);
      std::printf("%-34s %10.3f ms\n", "empty dispatch (1 texel)", medianNodeMs(exec, random({1, 4, 1, 1}, rng), reps));
    }

    const Case cases[] = {
        {"GEMM 1369x1152x384 (ViT-S qkv)", {1, 384, 1, 1369}, {1152, 384, 1, 1}, {}},
        {"GEMM 1369x1536x384 (ViT-S fc1)", {1, 384, 1, 1369}, {1536, 384, 1, 1}, {}},
        {"GEMM 1369x384x1536 (ViT-S fc2)", {1, 1536, 1, 1369}, {384, 1536, 1, 1}, {}},
        {"conv3x3 128->128 @120x160", {1, 128, 120, 160}, {128, 128, 3, 3}, {.padH = 1, .padW = 1}},
    };
    std::printf("%-34s %10s %10s %10s\n", "kernel", "GFLOP", "ms", "GFLOPS");
    for (const Case& c : cases) {
      Graph g;
      auto x = g.input("x", c.input);
      auto w = g.constant("w", random(c.weight, rng));
      auto b = g.constant("b", random({1, c.weight.n, 1, 1}, rng));
      g.output("y", g.conv2d(x, w, b, c.params));
      report(ctx, g, options, c.name, random(c.input, rng), reps);
    }

    const TransposedCase transposed[] = {
        {"convT k4s4 256->256 @37x49 (DAv2-L)", {1, 256, 37, 49}, {256, 256, 4, 4}, {.strideH = 4, .strideW = 4}},
        {"convT k2s2 512->512 @37x49 (DAv2-L)", {1, 512, 37, 49}, {512, 512, 2, 2}, {.strideH = 2, .strideW = 2}},
        {"convT k4s4 48->48 @37x49 (DAv2-S)", {1, 48, 37, 49}, {48, 48, 4, 4}, {.strideH = 4, .strideW = 4}},
        {"convT k4s2p1 160->96 @15x20 (IGEV)", {1, 160, 15, 20}, {160, 96, 4, 4},
         {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}},
        {"convT k4s2p1 64->9 @240x320 (IGEV)", {1, 64, 240, 320}, {64, 9, 4, 4},
         {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}},
    };
    for (const TransposedCase& c : transposed) {
      Graph g;
      auto x = g.input("x", c.input);
      auto w = g.constant("w", random(c.weight, rng));
      auto b = g.constant("b", random({1, c.weight.c, 1, 1}, rng));
      g.output("y", g.convTranspose2d(x, w, b, c.params));
      report(ctx, g, options, c.name, random(c.input, rng), reps);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "cogstereo-bench-kernels: %s\n", e.what());
    return 1;
  }
  return 0;
}
