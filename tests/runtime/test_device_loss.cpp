// Device loss and hangs: a wait that finds the device lost or runs past the GPU timeout is an
// ErrorKind::DeviceLost error naming the device and what it was running, and the Context then
// refuses new work with the reason. The loss is simulated after the real wait (the hook of
// COGSTEREO_SIMULATE_GPU_FAULT); the timeout is also met for real, with a timeout of 1 us.
#include <doctest/doctest.h>

#include <cstdlib>
#include <limits>

#include "test_util.hpp"
#include "vk/context_impl.hpp"
#include "vk/device_wait.hpp"

using namespace testutil;

namespace {

// Three 3x3 convolutions of 16 channels, marked as two segments ("first", then the rest).
Graph markedChain(int64_t size) {
  Graph g;
  TensorRef t = g.input("x", {1, 16, size, size});
  for (int i = 0; i < 3; ++i) {
    t = g.conv2d(t, g.constant("w" + std::to_string(i), randomTensor({16, 16, 3, 3}, 50 + i, -0.2f, 0.2f)),
                 std::nullopt, {.padH = 1, .padW = 1}, {Activation::Tanh});
    if (i == 0) g.mark("first");
  }
  g.output("y", t);
  return g;
}

ContextOptions validated() {
  ContextOptions o;
  o.validation = true;
  return o;
}

// The next wait of ctx, counted from now (1: the next one), reports result.
void failWait(Context& ctx, int fromNow, VkResult result) {
  ctx.impl().simulatedFault = {result, ctx.impl().waits + fromNow};
}

std::string deviceLostError(const std::function<void()>& f) { return errorOfKind(ErrorKind::DeviceLost, f); }

bool has(const std::string& text, const std::string& part) {
  INFO(text);
  return text.find(part) != std::string::npos;
}

// After a loss: run and compile both refuse, naming the earlier loss.
void checkRefusesWork(Context& ctx, Executor& exec, const HostTensor& x, const std::string& reason) {
  CHECK(has(deviceLostError([&] { exec.run({{"x", x}}); }), "was lost earlier (" + reason));
  CHECK(has(deviceLostError([&] { Executor(ctx, markedChain(8)); }), "make a new Context to go on"));
}

}  // namespace

TEST_CASE("device loss: a device lost during a run is a DeviceLost error, and the Context refuses work after it") {
  for (const DeviceProfile profile : {DeviceProfile::None, DeviceProfile::Mobile}) {
    // No profile: lavapipe's one timeline-semaphore submission; mobile: one fence per segment.
    CAPTURE(static_cast<int>(profile));
    Context ctx(validated());
    CompileOptions options;
    options.deviceProfile = profile;
    Executor exec(ctx, markedChain(32), options);
    const HostTensor x = randomTensor({1, 16, 32, 32}, 3);
    const HostTensor y = exec.run({{"x", x}}).at("y");
    CHECK(allFinite(y));
    failWait(ctx, 2, VK_ERROR_DEVICE_LOST);  // the second segment's wait
    const std::string message = deviceLostError([&] { exec.run({{"x", x}}); });
    CHECK(has(message, "device '" + ctx.device().name + "' was lost while running segment 2 of 2 of the graph"));
    CHECK(has(message, "VK_ERROR_DEVICE_LOST"));
    checkRefusesWork(ctx, exec, x, "a wait returned VK_ERROR_DEVICE_LOST");
    CHECK(ctx.validationMessages().empty());
  }
}

TEST_CASE("device loss: a wait past the GPU timeout is a DeviceLost error naming the timeout") {
  Context ctx(validated());
  Executor exec(ctx, markedChain(32));
  const HostTensor x = randomTensor({1, 16, 32, 32}, 4);
  failWait(ctx, 1, VK_TIMEOUT);
  const std::string message = deviceLostError([&] { exec.run({{"x", x}}); });
  CHECK(has(message, "did not finish segment 1 of 2 ('first') of the graph within the GPU timeout of 600 s"));
  CHECK(has(message, "COGSTEREO_GPU_TIMEOUT"));
  checkRefusesWork(ctx, exec, x, "a wait ran past the GPU timeout of 600 s");
  CHECK(ctx.validationMessages().empty());
}

TEST_CASE("device loss: a compile whose warm-up loses the device fails with the same error") {
  Context ctx(validated());
  failWait(ctx, 1, VK_ERROR_DEVICE_LOST);
  // Where the driver compiles at pipeline creation the warm-up does not run unless asked for.
  const CompileOptions warmUp{.warmup = true};
  CHECK(has(deviceLostError([&] { Executor(ctx, markedChain(8), warmUp); }),
            "was lost while running the warm-up dispatches"));
  CHECK(has(deviceLostError([&] { Executor(ctx, markedChain(8)); }), "was lost earlier"));
  CHECK(ctx.validationMessages().empty());
}

TEST_CASE(
    "device loss: a real timeout: work still running when a 1 us wait gives up is waited for before it is freed") {
  Context ctx(validated());
  // About 1 GFLOP: milliseconds on any device, far beyond a microsecond.
  const Graph g = markedChain(256);
  std::unique_ptr<Executor> exec = std::make_unique<Executor>(ctx, g);
  ctx.impl().gpuTimeoutNs = 1000;
  const HostTensor x = randomTensor({1, 16, 256, 256}, 5);
  CHECK(has(deviceLostError([&] { exec->run({{"x", x}}); }), "within the GPU timeout of 1e-06 s"));
  exec.reset();  // settles first: the validation layer reports any object freed while in use
  CHECK(ctx.validationMessages().empty());
}

TEST_CASE("device loss: the GPU timeout and simulated faults are read from the options and the environment") {
  using cogstereo::vk::gpuTimeoutNs;
  CHECK(gpuTimeoutNs(2.5) == 2'500'000'000ull);
  CHECK(gpuTimeoutNs(1e12) == std::numeric_limits<uint64_t>::max());
  CHECK(has(errorOf([] { gpuTimeoutNs(-1); }), "ContextOptions::gpuTimeoutSeconds: expected a positive number"));
  ::setenv("COGSTEREO_GPU_TIMEOUT", "30", 1);
  CHECK(gpuTimeoutNs(0) == 30'000'000'000ull);
  ::setenv("COGSTEREO_GPU_TIMEOUT", "soon", 1);
  CHECK(has(errorOf([] { gpuTimeoutNs(0); }), "COGSTEREO_GPU_TIMEOUT 'soon': expected a positive number"));
  ::unsetenv("COGSTEREO_GPU_TIMEOUT");
  CHECK(gpuTimeoutNs(0) == 600'000'000'000ull);

  using cogstereo::vk::simulatedFaultFromEnvironment;
  CHECK(simulatedFaultFromEnvironment().result == VK_SUCCESS);
  ::setenv("COGSTEREO_SIMULATE_GPU_FAULT", "timeout@3", 1);
  CHECK(simulatedFaultFromEnvironment().result == VK_TIMEOUT);
  CHECK(simulatedFaultFromEnvironment().atWait == 3);
  ::setenv("COGSTEREO_SIMULATE_GPU_FAULT", "device-lost", 1);
  CHECK(simulatedFaultFromEnvironment().result == VK_ERROR_DEVICE_LOST);
  CHECK(simulatedFaultFromEnvironment().atWait == 1);
  for (const char* bad : {"lost", "timeout@0", "timeout@x", "device-lost@"}) {
    ::setenv("COGSTEREO_SIMULATE_GPU_FAULT", bad, 1);
    CHECK(has(errorOf([] { simulatedFaultFromEnvironment(); }), "expected device-lost or timeout"));
  }
  ::unsetenv("COGSTEREO_SIMULATE_GPU_FAULT");
}
