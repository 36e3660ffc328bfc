// fp16 arithmetic (CompileOptions::fp16Arithmetic): when it is chosen, refused with a clear
// error, which kernels it puts on conv_gemm_f16, and a GPU-profiled run of it beside fp32.
// The kernel cases (conv2d, linear) hold the twin to the reference; tests/models/test_fp16.cpp
// bounds its error on the models' goldens.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "graph/precision_plan.hpp"
#include "test_util.hpp"
#include "vk/shader_registry.hpp"

using namespace testutil;
using cogstereo::graph::fp16Arithmetic;

namespace {

CompileOptions fp16(std::optional<bool> arithmetic) {
  CompileOptions o;
  o.precision = Precision::FP16;
  o.fp16Arithmetic = arithmetic;
  return o;
}

// x -> 3x3 conv "a" (16 -> 16, Winograd's shape) -> ReLU -> linear "b" -> output.
struct ConvGraph {
  Graph g;
  ConvGraph() {
    const TensorRef x = g.input("x", {1, 16, 12, 12});
    const TensorRef a = g.conv2d(x, g.constant("a.w", randomTensor({16, 16, 3, 3}, 1, -0.2f, 0.2f)), std::nullopt,
                                 {.padH = 1, .padW = 1}, {Activation::ReLU}, "a");
    g.output("y",
             g.conv2d(a, g.constant("b.w", randomTensor({8, 16, 1, 1}, 2, -0.3f, 0.3f)), std::nullopt, {}, {}, "b"));
  }
};

bool runsHalf(const Executor& exec, const std::string& node) {
  const std::vector<std::string> shaders = exec.shadersOf(node);
  return std::find(shaders.begin(), shaders.end(), "conv_gemm_f16") != shaders.end();
}

}  // namespace

TEST_CASE(
    "fp16 arithmetic is chosen on GPUs with shaderFloat16 under fp16 storage, and refused by name where it cannot "
    "run") {
  const bool built = cogstereo::vk::shaderBuilt(cogstereo::vk::Shader::conv_gemm_f16);
  DeviceInfo gpu = context().device();
  gpu.type = DeviceType::DiscreteGpu;
  gpu.shaderFloat16 = true;
  DeviceInfo cpu = gpu;
  cpu.type = DeviceType::Cpu;
  DeviceInfo lacking = gpu;
  lacking.shaderFloat16 = false;

  CHECK(fp16Arithmetic(fp16(std::nullopt), gpu) == built);
  CHECK_FALSE(fp16Arithmetic(fp16(std::nullopt), cpu));      // no fp16 ALUs: slower, not faster
  CHECK_FALSE(fp16Arithmetic(fp16(std::nullopt), lacking));  // falls back to fp32 arithmetic
  CHECK_FALSE(fp16Arithmetic(CompileOptions{}, gpu));        // fp32 storage: fp32 arithmetic
  CHECK_FALSE(fp16Arithmetic(fp16(false), gpu));
  if (built) CHECK(fp16Arithmetic(fp16(true), cpu));  // asked for: runs on a CPU driver too (tests)

  const std::string noFeature = "fp16 arithmetic needs the shaderFloat16 feature, which " + lacking.name;
  CHECK_THROWS_WITH(fp16Arithmetic(fp16(true), lacking), doctest::Contains(noFeature.c_str()));
  CompileOptions fp32 = fp16(true);
  fp32.precision = Precision::FP32;
  CHECK_THROWS_WITH(fp16Arithmetic(fp32, gpu), doctest::Contains("it needs precision fp16, not fp32"));
}

TEST_CASE("under a GPU profile fp16 storage computes the GEMM convolutions in fp16, close to fp32") {
  const ConvGraph c;
  const HostTensor x = randomTensor({1, 16, 12, 12}, 3);
  CompileOptions plain = poisoned();
  plain.deviceProfile = DeviceProfile::None;
  const HostTensor want = Executor(context(), c.g, plain).run({{"x", x}}).at("y");

  CompileOptions storage = fp16(std::nullopt);
  storage.poisonMemory = true;
  storage.deviceProfile = DeviceProfile::None;
  Executor onCpu(context(), c.g, storage);  // this machine's drivers are CPU devices
  CHECK_FALSE(onCpu.fp16Arithmetic());
  CHECK_FALSE(runsHalf(onCpu, "b"));

  CompileOptions desktop = storage;
  desktop.deviceProfile = DeviceProfile::Desktop;
  Executor exec(context(), c.g, desktop);
  if (!context().device().shaderFloat16) {
    CHECK_FALSE(exec.fp16Arithmetic());  // SwiftShader: fp16 storage alone
    MESSAGE(context().device().name << " has no shaderFloat16: the fp16 twin was not run");
    return;
  }
  REQUIRE(exec.fp16Arithmetic());
  CHECK(runsHalf(exec, "a"));
  CHECK(runsHalf(exec, "b"));
  const HostTensor half = exec.run({{"x", x}}).at("y");
  const HostTensor halfStorage = onCpu.run({{"x", x}}).at("y");
  double range = 0;
  for (float v : want.data) range = std::max(range, double(std::fabs(v)));
  const Comparison e = compare(half, want, {1e-2 * range, 0.0});
  CHECK_MESSAGE(e.violations == 0, e.str());
  CHECK_FALSE(sameBits(half, halfStorage));  // the sums did round to fp16
}

TEST_CASE("under a GPU profile every GEMM convolution runs its fp16 twin: 3-D and transposed as well") {
  Graph g;
  const auto volume = [](int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) {
    return Shape{.n = n, .c = c, .h = h, .w = w, .d = d};
  };
  const TensorRef x = g.input("x", volume(1, 8, 4, 6, 6));
  const TensorRef c3 =
      g.conv3d(x, g.constant("c3.w", randomTensor(volume(8, 8, 3, 3, 3), 1)), std::nullopt, {.pad = 1}, {}, "conv3d");
  const TensorRef t3 = g.convTranspose3d(c3, g.constant("t3.w", randomTensor(volume(8, 4, 4, 4, 4), 2)), std::nullopt,
                                         {.stride = 2, .pad = 1}, {}, "transposed3d");
  g.output("volume", t3);
  const TensorRef image = g.input("image", {1, 8, 6, 6});
  g.output("image_up", g.convTranspose2d(image, g.constant("t2.w", randomTensor({8, 4, 4, 4}, 3)), std::nullopt,
                                         {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, {}, "transposed2d"));
  CompileOptions o = fp16(std::nullopt);
  o.deviceProfile = DeviceProfile::Desktop;
  Executor exec(context(), g, o);
  const bool twins = context().device().shaderFloat16;  // SwiftShader: none, fp16 storage alone
  CHECK(exec.fp16Arithmetic() == twins);
  // Not a structured binding: Clang before 16 cannot capture one (CAPTURE is a lambda).
  for (const std::pair<std::string, std::string>& kernel :
       {std::pair<std::string, std::string>{"conv3d", "conv3d_gemm"},
        {"transposed3d", "conv_transpose3d_gemm"},
        {"transposed2d", "conv_transpose_gemm"}}) {
    CAPTURE(kernel.first);
    CHECK(exec.shadersOf(kernel.first) == std::vector<std::string>{kernel.second + (twins ? "_f16" : "")});
  }
}

TEST_CASE("Winograd's batched GEMM keeps fp32 arithmetic when fp16 arithmetic is asked for") {
  const ConvGraph c;
  CompileOptions o = fp16(true);
  o.winograd = true;
  o.subgroupGemm = false;
  if (!context().device().shaderFloat16) {  // SwiftShader: asking for it is an error
    CHECK_THROWS_WITH(Executor(context(), c.g, o), doctest::Contains("needs the shaderFloat16 feature"));
    return;
  }
  Executor exec(context(), c.g, o);
  const std::vector<std::string> a = exec.shadersOf("a");
  CHECK(std::find(a.begin(), a.end(), "winograd_input") != a.end());
  CHECK(std::find(a.begin(), a.end(), "conv_gemm") != a.end());
  CHECK_FALSE(runsHalf(exec, "a"));
  CHECK(runsHalf(exec, "b"));  // the linear layer after it does run fp16
}
