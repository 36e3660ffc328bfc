// cogstereo graph-demo: a small graph with a node of each kernel family, run on the device and
// checked against the CPU reference; a quick check that an installation works end to end.
#include <cmath>
#include <cstdio>
#include <random>

#include "cli/commands.hpp"
#include "cogstereo/cogstereo.hpp"
#include "ops/reference.hpp"

namespace cogstereo::cli {

namespace {
HostTensor randomTensor(Shape s, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}
}  // namespace

int graphDemoCommand(int argc, char** argv) {
  Args args("graph-demo",
            "Runs a small conv/depthwise/linear graph on the device and compares it with the CPU reference.");
  addDeviceOptions(args);
  addPrecisionOption(args);
  if (!args.parse(argc, argv, 2)) return 0;
  Context ctx(contextOptions(args));
  std::printf("device: %s (%s)\n", ctx.device().name.c_str(), deviceTypeName(ctx.device().type));
  std::mt19937 rng(7);
  // stem conv 3x3 s2 + ReLU6, depthwise 3x3 + ReLU6, 1x1 projection, residual add, then a
  // 1x1 layer with GELU: one node of each kernel family.
  Graph g;
  auto x = g.input("image", {1, 3, 64, 96});
  auto y = g.conv2d(x, g.constant("stem.w", randomTensor({32, 3, 3, 3}, rng, 0.3f)),
                    g.constant("stem.b", randomTensor({1, 32, 1, 1}, rng, 0.1f)),
                    {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, {Activation::ReLU6}, "stem");
  auto d = g.conv2d(y, g.constant("dw.w", randomTensor({32, 1, 3, 3}, rng, 0.3f)), std::nullopt,
                    {.padH = 1, .padW = 1, .groups = 32}, {Activation::ReLU6}, "depthwise");
  auto p = g.conv2d(d, g.constant("pw.w", randomTensor({32, 32, 1, 1}, rng, 0.2f)), std::nullopt, {}, {}, "project");
  auto r = g.add(p, y, "residual");
  auto mlp = g.conv2d(r, g.constant("mlp.w", randomTensor({64, 32, 1, 1}, rng, 0.2f)),
                      g.constant("mlp.b", randomTensor({1, 64, 1, 1}, rng, 0.1f)), {}, {Activation::GELU}, "mlp");
  g.output("features", mlp);

  CompileOptions copt;
  copt.profile = true;
  copt.precision = precisionOption(args);
  copt.fp16Arithmetic = fp16ArithmeticOption(args);
  Executor exec(ctx, g, copt);
  const HostTensor image = randomTensor({1, 3, 64, 96}, rng, 1.0f);
  const HostTensor a = exec.run({{"image", image}}).at("features");
  const HostTensor b = ops::referenceRun(g, {{"image", image}}).at("features");
  double maxAbs = 0, maxRef = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    maxAbs = std::max(maxAbs, static_cast<double>(std::fabs(a.data[i] - b.data[i])));
    maxRef = std::max(maxRef, static_cast<double>(std::fabs(b.data[i])));
  }
  for (const auto& t : exec.lastTimings()) std::printf("  %-10s %-10s %8.3f ms\n", t.node.c_str(), t.op.c_str(), t.ms);
  std::printf("graph-demo: output %s, max |device - reference| = %.3g (max |reference| %.3g), %zu pipelines\n",
              a.shape.str().c_str(), maxAbs, maxRef, exec.pipelineCount());
  // fp16 storage rounds each stored layer by up to 2^-11 of its values.
  const double tolerance = copt.precision == Precision::FP16 ? 1e-2 : 1e-4;
  if (maxAbs > tolerance * std::max(1.0, maxRef)) {
    std::fprintf(stderr, "graph-demo: FAILED, the device result differs from the reference\n");
    return 1;
  }
  if (ctx.validationEnabled() && !ctx.validationMessages().empty()) {
    std::fprintf(stderr, "graph-demo: FAILED, %zu validation messages\n", ctx.validationMessages().size());
    return 1;
  }
  return 0;
}

}  // namespace cogstereo::cli
