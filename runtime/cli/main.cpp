// The cogstereo command line. Until the models land (issues 4-6) it lists devices and runs a
// small built-in graph against the CPU reference, so a fresh install can be checked end to end.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "cogstereo/cogstereo.hpp"
#include "ops/reference.hpp"
#include "vk/shader_registry.hpp"

namespace {

using namespace cogstereo;

const char* kUsage =
    "usage: cogstereo <command> [options]\n"
    "\n"
    "commands:\n"
    "  devices            list the Vulkan devices and what the runtime reads from each\n"
    "  graph-demo         run a small conv/linear graph on the device and check it\n"
    "                     against the CPU reference (the models are not built yet)\n"
    "\n"
    "options:\n"
    "  --device N|NAME    device index or name substring (also COGSTEREO_DEVICE)\n"
    "  --validation       enable the Vulkan validation layer (also COGSTEREO_VALIDATION=1)\n"
    "  --help             this text\n";

std::string bytes(uint64_t b) {
  char s[64];
  if (b >= (1ull << 30)) std::snprintf(s, sizeof s, "%.1f GiB", b / double(1ull << 30));
  else std::snprintf(s, sizeof s, "%.1f MiB", b / double(1ull << 20));
  return s;
}

void printDevice(const DeviceInfo& d) {
  std::printf("%u: %s (%s)\n", d.index, d.name.c_str(), deviceTypeName(d.type));
  std::printf("   driver %s %s, Vulkan %s, vendor 0x%04x device 0x%04x\n", d.driverName.c_str(), d.driverInfo.c_str(),
              vulkanVersionString(d.apiVersion).c_str(), d.vendorId, d.deviceId);
  std::printf("   maxStorageBufferRange %s, maxTexelBufferElements %llu, maxMemoryAllocationSize %s\n",
              bytes(d.maxStorageBufferRange).c_str(), static_cast<unsigned long long>(d.maxTexelBufferElements),
              bytes(d.maxMemoryAllocationSize).c_str());
  std::printf("   shared memory %u B, workgroup invocations %u, subgroup %u (shuffle %s, arithmetic %s)\n",
              d.maxComputeSharedMemorySize, d.maxComputeWorkGroupInvocations, d.subgroupSize,
              d.subgroupShuffle ? "yes" : "no", d.subgroupArithmetic ? "yes" : "no");
  std::printf("   fp16 arithmetic %s, 16-bit storage %s, timestamps %s (%.2f ns), device-local %s\n",
              d.shaderFloat16 ? "yes" : "no", d.storageBuffer16BitAccess ? "yes" : "no", d.timestamps ? "yes" : "no",
              d.timestampPeriodNs, bytes(d.deviceLocalBytes).c_str());
  std::printf("   kernels: %s\n", d.preferSharedMemory() ? "shared-memory tiling" : "texel-buffer register blocking (CPU device)");
}

int devices() {
  const auto list = listDevices();
  if (list.empty()) {
    std::fprintf(stderr, "cogstereo: no Vulkan device found (install mesa-vulkan-drivers for lavapipe)\n");
    return 1;
  }
  for (const auto& d : list) printDevice(d);
  std::string features;
  for (const auto& f : vk::shaderCompilerFeatures()) features += (features.empty() ? "" : ", ") + f;
  std::printf("shader compiler features in this build: %s\n", features.empty() ? "none" : features.c_str());
  return 0;
}

HostTensor randomTensor(Shape s, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

// stem conv 3x3 s2 + ReLU6, depthwise 3x3 + ReLU6, 1x1 projection, residual add, then a
// linear layer with GELU over the pixels as tokens: one node of each kernel family.
int graphDemo(const ContextOptions& options) {
  Context ctx(options);
  std::printf("device: %s (%s)\n", ctx.device().name.c_str(), deviceTypeName(ctx.device().type));
  std::mt19937 rng(7);
  Graph g;
  auto x = g.input("image", {1, 3, 64, 96});
  auto w0 = g.constant("stem.w", randomTensor({32, 3, 3, 3}, rng, 0.3f));
  auto b0 = g.constant("stem.b", randomTensor({1, 32, 1, 1}, rng, 0.1f));
  auto y = g.conv2d(x, w0, b0, {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, {Activation::ReLU6}, "stem");
  auto wd = g.constant("dw.w", randomTensor({32, 1, 3, 3}, rng, 0.3f));
  auto d = g.conv2d(y, wd, std::nullopt, {.padH = 1, .padW = 1, .groups = 32}, {Activation::ReLU6}, "depthwise");
  auto wp = g.constant("pw.w", randomTensor({32, 32, 1, 1}, rng, 0.2f));
  auto p = g.conv2d(d, wp, std::nullopt, {}, {}, "project");
  auto r = g.add(p, y, "residual");
  // {1, 32, 32, 48} pixels seen as a token matrix {1, 32, 1, 1536}: same memory layout
  auto tokens = g.conv2d(r, g.constant("tok.w", randomTensor({64, 32, 1, 1}, rng, 0.2f)),
                         g.constant("tok.b", randomTensor({1, 64, 1, 1}, rng, 0.1f)), {}, {Activation::GELU}, "mlp");
  g.output("features", tokens);

  CompileOptions copt;
  copt.profile = true;
  Executor exec(ctx, g, copt);
  const HostTensor image = randomTensor({1, 3, 64, 96}, rng, 1.0f);
  const auto out = exec.run({{"image", image}});
  const auto ref = ops::referenceRun(g, {{"image", image}});
  const HostTensor& a = out.at("features");
  const HostTensor& b = ref.at("features");
  double maxAbs = 0, maxRef = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    maxAbs = std::max(maxAbs, static_cast<double>(std::fabs(a.data[i] - b.data[i])));
    maxRef = std::max(maxRef, static_cast<double>(std::fabs(b.data[i])));
  }
  for (const auto& t : exec.lastTimings()) std::printf("  %-10s %-10s %8.3f ms\n", t.node.c_str(), t.op.c_str(), t.ms);
  std::printf("graph-demo: output %s, max |device - reference| = %.3g (max |reference| %.3g), %zu pipelines, %zu arenas\n",
              a.shape.str().c_str(), maxAbs, maxRef, exec.pipelineCount(), exec.memoryPlan().arenaBytes.size());
  std::printf("graph-demo: the stereo and depth models arrive with issues 4-6; this checks the runtime only\n");
  const bool ok = maxAbs <= 1e-4 * std::max(1.0, maxRef);
  if (!ok) std::fprintf(stderr, "graph-demo: FAILED, the device result differs from the reference\n");
  if (ctx.validationEnabled() && !ctx.validationMessages().empty()) {
    std::fprintf(stderr, "graph-demo: FAILED, %zu validation messages\n", ctx.validationMessages().size());
    return 1;
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string command;
  ContextOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--device") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "cogstereo: --device needs a value (an index or a name substring)\n");
        return 2;
      }
      options.device = argv[++i];
    } else if (a == "--validation") {
      options.validation = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "cogstereo: unknown option '%s'\n%s", a.c_str(), kUsage);
      return 2;
    } else if (command.empty()) {
      command = a;
    } else {
      std::fprintf(stderr, "cogstereo: unexpected argument '%s'\n", a.c_str());
      return 2;
    }
  }
  try {
    if (command == "devices") return devices();
    if (command == "graph-demo") return graphDemo(options);
    if (command.empty()) std::fprintf(stderr, "cogstereo: no command given\n%s", kUsage);
    else std::fprintf(stderr, "cogstereo: unknown command '%s'\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "cogstereo: %s\n", e.what());
    return 1;
  }
}
