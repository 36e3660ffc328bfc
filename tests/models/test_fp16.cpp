// fp16 storage (CompileOptions::precision = FP16) on the models' goldens: the error it adds to
// each output, measured against the reference and bounded here, and the device memory it saves;
// then the same with fp16 arithmetic in the GEMM convolutions (CompileOptions::fp16Arithmetic).
// With fp32 arithmetic the error is the rounding of stored weights and activations. The bounds
// are about 2.5 times what lavapipe measured (in the comments), the stated fractions of the
// reference's range.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/igev.hpp"
#include "golden_util.hpp"

using namespace testutil;

namespace {

// The device memory of the graph's weights and activations: compiled with Winograd off, as fp16
// storage runs it (conv2d_winograd.cpp), so that the same kernels are compared.
struct Footprint {
  uint64_t activationBytes = 0, weightBytes = 0;
};
Footprint footprint(const Graph& g, Precision precision) {
  CompileOptions o;
  o.precision = precision;
  o.winograd = false;
  o.warmup = false;
  const Executor exec(context(), g, o);
  return {exec.memoryPlan().totalBytes(), exec.weightBytes()};
}

double rangeOf(const HostTensor& t) {
  double range = 0;
  for (float v : t.data) range = std::max(range, double(std::fabs(v)));
  return range;
}

double meanAbsError(const HostTensor& a, const HostTensor& b) {
  double sum = 0;
  for (size_t i = 0; i < a.data.size(); ++i) sum += std::fabs(double(a.data[i]) - double(b.data[i]));
  return sum / static_cast<double>(a.data.size());
}

// Bounds on an fp16 run's error against the reference, as fractions of the reference's range:
// its largest and its mean.
struct Bounds {
  double maxOfRange, meanOfRange;
};

// A model's golden: its graph, inputs, and the reference's output.
struct ModelGolden {
  std::string what, output;
  Graph graph;
  std::map<std::string, HostTensor> inputs;
  HostTensor reference;
};

ModelGolden igevGolden() {
  const Golden golden = loadGolden("igev_64x96", "igev");
  const WeightStore weights(golden.weightsPath);
  const int iters = std::stoi(golden.store.metadataValue("iters"));
  const HostTensor left = goldenImage(golden.store, "input.left"), right = goldenImage(golden.store, "input.right");
  return {"IGEV",
          "disparity",
          buildIgevGraph(weights, IgevConfig::fromWeights(weights), left.shape.h, left.shape.w, {.iterations = iters}),
          {{"left", igevNormalize(left)}, {"right", igevNormalize(right)}},
          goldenImage(golden.store, "stage.disp_up")};
}

ModelGolden dav2Golden() {
  Golden golden = loadGolden("dav2-vits_60x80", "dav2");
  const WeightStore weights(golden.weightsPath);
  const WeightInfo* in = golden.store.find("input.dav2");
  const WeightInfo* raw = golden.store.find("input.image_bgr");
  REQUIRE((in && raw));
  const Shape inShape{in->shape[0], in->shape[1], in->shape[2], in->shape[3]};
  return {"DAv2-S",
          "depth",
          buildDav2Graph(weights, Dav2Config::fromWeights(weights), inShape.h, inShape.w, raw->shape[0], raw->shape[1],
                         false),
          {{"image", stage(golden.store, "input.dav2", inShape)}},
          stage(golden.store, "stage.depth_resized", Shape{1, 1, raw->shape[0], raw->shape[1]})};
}

ModelGolden demoGolden() {
  const WeightStore ref(std::string(COGSTEREO_TEST_DATA) + "/cogstereo-demo-bundled_96x128.safetensors");
  const WeightStore weights(COGSTEREO_TEST_BUNDLED_WEIGHTS);
  const int iters = std::stoi(ref.metadataValue("iters"));
  const HostTensor left = goldenImage(ref, "input.left"), right = goldenImage(ref, "input.right");
  const HostTensor dav2 = goldenImage(ref, "input.dav2");
  return {"CogStereo demo",
          "disparity",
          buildCogStereoGraph(weights, CogStereoConfig::fromWeights(weights), left.shape.h, left.shape.w, dav2.shape.h,
                              dav2.shape.w, {.iterations = iters}),
          {{"left", igevNormalize(left)}, {"right", igevNormalize(right)}, {"dav2", dav2}},
          goldenImage(ref, "stage.disp_up")};
}

// One fp16 run's error against the reference, checked against `bounds`.
void checkError(const ModelGolden& m, const std::string& how, const CompileOptions& options, Bounds bounds) {
  const HostTensor ours = Executor(context(), m.graph, options).run(m.inputs).at(m.output);
  const double range = rangeOf(m.reference);
  const Comparison e = compare(ours, m.reference, {bounds.maxOfRange * range, 0.0});
  const double mean = meanAbsError(ours, m.reference);
  MESSAGE(m.what << " " << m.output << ", " << how << " (range " << range << "): max abs error " << e.maxAbs << " ("
                 << e.maxAbs / range << " of the range), mean " << mean << " (" << mean / range << ")");
  CHECK(allFinite(ours));
  CHECK_MESSAGE(e.violations == 0, e.str());
  CHECK(mean <= bounds.meanOfRange * range);
}

CompileOptions fp16(bool arithmetic) {
  CompileOptions o = poisoned();
  o.precision = Precision::FP16;
  o.fp16Arithmetic = arithmetic;
  return o;
}

// fp16 storage within its bounds, with about half the device memory for weights and
// activations (not exactly: graph inputs, outputs and pinned tensors keep fp32).
void checkStorage(const ModelGolden& m, Bounds bounds) {
  checkError(m, "fp16 storage", fp16(false), bounds);
  const Footprint fp32 = footprint(m.graph, Precision::FP32), fp16 = footprint(m.graph, Precision::FP16);
  MESSAGE(m.what << ": activations " << fp32.activationBytes << " -> " << fp16.activationBytes << " bytes, weights "
                 << fp32.weightBytes << " -> " << fp16.weightBytes);
  CHECK(fp16.weightBytes <= fp32.weightBytes * 0.55);
  CHECK(fp16.activationBytes <= fp32.activationBytes * 0.55);
}

// fp16 arithmetic (forced on) within its bounds; on a device without shaderFloat16 (SwiftShader)
// asking for it must be refused by name instead.
void checkArithmetic(const ModelGolden& m, Bounds bounds) {
  if (!context().device().shaderFloat16) {
    CHECK_THROWS_WITH(Executor(context(), m.graph, fp16(true)), doctest::Contains("needs the shaderFloat16 feature"));
    return;
  }
  checkError(m, "fp16 arithmetic", fp16(true), bounds);
}

}  // namespace

TEST_CASE("IGEV in fp16 storage stays near the reference's disparity with half the memory") {
  checkStorage(igevGolden(), {6e-4, 6e-5});  // measured 2.3e-4, 2.3e-5
}

TEST_CASE("IGEV in fp16 arithmetic stays near the reference's disparity") {
  checkArithmetic(igevGolden(), {4e-3, 5e-4});  // measured 1.59e-3, 2.0e-4
}

TEST_CASE("DAv2 ViT-S in fp16 storage stays near the reference's depth with half the memory") {
  checkStorage(dav2Golden(), {6e-3, 3e-4});  // measured 2.4e-3, 1.1e-4
}

TEST_CASE("DAv2 ViT-S in fp16 arithmetic stays near the reference's depth") {
  checkArithmetic(dav2Golden(), {5e-2, 2.6e-3});  // measured 2.00e-2, 1.05e-3: the ViT's 1536-long sums
}

TEST_CASE("the bundled demo in fp16 storage stays near the reference's disparity") {
  // Measured 7.7e-3 and 1.2e-4 on the weights bundled 2026-12-25, whose GRU iterations make real
  // updates (the earlier file's, 1.3e-3 and 1.8e-4, barely moved the disparity): 64 of 12288
  // pixels lie above 3e-3 of the range. Not yet traced to the op that adds it.
  checkStorage(demoGolden(), {1.5e-2, 4e-4});
}

TEST_CASE("the bundled demo in fp16 arithmetic stays near the reference's disparity") {
  checkArithmetic(demoGolden(), {3.8e-2, 7e-4});  // measured 1.51e-2, 2.8e-4
}
