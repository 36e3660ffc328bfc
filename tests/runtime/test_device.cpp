// Device listing, DeviceInfo contents and device choice (on the real devices and on made-up ones).
#include <doctest/doctest.h>

#include <vulkan/vulkan.h>

#include <algorithm>
#include <cstdlib>

#include "test_util.hpp"
#include "vk/device_choice.hpp"
#include "vk/device_profile.hpp"

using namespace testutil;

TEST_CASE("devices are listed with the limits the runtime relies on") {
  const auto devices = listDevices();
  REQUIRE(!devices.empty());
  for (const auto& d : devices) {
    CAPTURE(d.name);
    CHECK(!d.name.empty());
    CHECK(d.maxStorageBufferRange >= (1u << 27));  // Vulkan guarantees 2^27
    CHECK(d.maxTexelBufferElements >= 65536);
    CHECK(d.maxComputeWorkGroupInvocations >= 128);
    CHECK(d.maxComputeSharedMemorySize >= 16384);
    CHECK(d.minStorageBufferOffsetAlignment >= 1);
    CHECK(d.subgroupSize >= 1);
    CHECK(d.preferSharedMemory() == !d.isCpu());
  }
}

TEST_CASE("the default device is a GPU when there is one, lavapipe otherwise") {
  const auto devices = listDevices();
  bool anyGpu = false;
  for (const auto& d : devices) anyGpu = anyGpu || !d.isCpu();
  // The shared context may have been forced by COGSTEREO_DEVICE; check the choice directly.
  ContextOptions o;
  o.device = "";
  const char* forced = std::getenv("COGSTEREO_DEVICE");
  if (forced && *forced) return;  // the environment overrides the default by design
  Context ctx(o);
  CHECK(ctx.device().isCpu() == !anyGpu);
}

TEST_CASE("a device is chosen by index or by name substring, case-insensitively") {
  const auto devices = listDevices();
  const auto& last = devices.back();
  ContextOptions byIndex;
  byIndex.device = std::to_string(last.index);
  CHECK(Context(byIndex).device().name == last.name);
  ContextOptions byName;
  std::string part = last.name.substr(0, 4);
  for (char& c : part) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  byName.device = part;
  CHECK(Context(byName).device().name.substr(0, 4) == last.name.substr(0, 4));
}

TEST_CASE("an unknown device is an error that lists the devices") {
  ContextOptions o;
  o.device = "no-such-gpu";
  CHECK_THROWS_WITH(Context{o}, doctest::Contains("no device matches 'no-such-gpu'; available devices: 0: "));
  o.device = "99";
  CHECK_THROWS_WITH(Context{o}, doctest::Contains("device index 99 is out of range; available devices: 0: "));
  try {
    Context ctx(o);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::InvalidArgument);
  }
}

namespace {
DeviceInfo fakeDevice(uint32_t index, const std::string& name, DeviceType type, uint64_t localBytes, uint64_t texels) {
  DeviceInfo d;
  d.index = index;
  d.name = name;
  d.type = type;
  d.apiVersion = VK_MAKE_API_VERSION(0, 1, 3, 0);
  d.computeQueue = true;
  d.rgba32fUniformTexelBuffer = true;
  d.deviceLocalBytes = localBytes;
  d.maxTexelBufferElements = texels;
  return d;
}
}  // namespace

TEST_CASE("the default device is the best usable one: GPU first, then device-local memory, then texel limit") {
  using cogstereo::vk::chooseDevice;
  constexpr uint64_t GiB = 1ull << 30;
  const DeviceInfo swiftshader = fakeDevice(0, "SwiftShader Device", DeviceType::Cpu, 2 * GiB, 65536);
  const DeviceInfo lavapipe = fakeDevice(1, "llvmpipe", DeviceType::Cpu, 2 * GiB, 1u << 27);
  DeviceInfo small = fakeDevice(2, "small GPU", DeviceType::DiscreteGpu, 4 * GiB, 1u << 27);
  DeviceInfo large = fakeDevice(3, "large GPU", DeviceType::DiscreteGpu, 24 * GiB, 1u << 27);
  CHECK(chooseDevice({swiftshader, lavapipe}, "") == 1);
  CHECK(chooseDevice({swiftshader, lavapipe, small, large}, "") == 3);
  // A GPU that misses a requirement is passed over, not chosen and then refused.
  large.rgba32fUniformTexelBuffer = false;
  CHECK(large.unmetRequirement() == "cannot read R32G32B32A32_SFLOAT uniform texel buffers, which every kernel uses");
  CHECK(chooseDevice({swiftshader, lavapipe, small, large}, "") == 2);
  small.apiVersion = VK_MAKE_API_VERSION(0, 1, 0, 0);
  CHECK(chooseDevice({lavapipe, small, large}, "") == 0);
  // Asked for by name, it is still the one given (the Context then refuses it with the reason).
  CHECK(chooseDevice({lavapipe, small, large}, "large") == 2);
  CHECK_THROWS_WITH(chooseDevice({small, large}, ""),
                    "no usable Vulkan device; 2: small GPU supports Vulkan 1.0 only; CogStereo-VK needs 1.1; 3: large "
                    "GPU cannot read R32G32B32A32_SFLOAT uniform texel buffers, which every kernel uses");
}

TEST_CASE("a device profile clamps the real limits to its class and never raises one") {
  using cogstereo::vk::profiledDevice;
  const DeviceInfo& real = context().device();
  const DeviceInfo mobile = profiledDevice(real, DeviceProfile::Mobile);
  CHECK(mobile.type == DeviceType::IntegratedGpu);
  CHECK(mobile.preferSharedMemory());
  CHECK(mobile.maxTexelBufferElements == std::min<uint64_t>(real.maxTexelBufferElements, 65536));
  CHECK(mobile.maxComputeSharedMemorySize == std::min<uint32_t>(real.maxComputeSharedMemorySize, 16384));
  CHECK(mobile.maxComputeWorkGroupInvocations == std::min<uint32_t>(real.maxComputeWorkGroupInvocations, 128));
  CHECK(mobile.maxStorageBufferRange == std::min<uint64_t>(real.maxStorageBufferRange, 128ull << 20));
  CHECK(mobile.offsetAlignment() == std::max<uint64_t>(real.offsetAlignment(), 256));
  const DeviceInfo desktop = profiledDevice(real, DeviceProfile::Desktop);
  CHECK(desktop.type == DeviceType::DiscreteGpu);
  CHECK(desktop.maxStorageBufferRange <= real.maxStorageBufferRange);
  CHECK(desktop.maxComputeSharedMemorySize <= real.maxComputeSharedMemorySize);
  CHECK(desktop.offsetAlignment() == std::max<uint64_t>(real.offsetAlignment(), 64));
  CHECK(profiledDevice(real, DeviceProfile::None).type == real.type);
  CHECK(cogstereo::vk::parseDeviceProfile("mobile") == DeviceProfile::Mobile);
  CHECK_THROWS_WITH(cogstereo::vk::parseDeviceProfile("phone"),
                    "device profile 'phone' is not one of: desktop, mobile, none");
}

TEST_CASE("a Context with synchronization validation runs a graph and the layer reports no hazard") {
  ContextOptions o;
  o.synchronizationValidation = true;
  Context ctx(o);
  CHECK(ctx.validationEnabled());
  // Each node reads what the one before wrote: a barrier must order every pair.
  Graph g;
  auto x = g.input("x", {1, 4, 8, 8});
  auto y = g.activation(g.add(x, x), {Activation::ReLU});
  g.output("y", g.mul(y, x));
  Executor exec(ctx, g);
  exec.run({{"x", HostTensor({1, 4, 8, 8}, 1.5f)}});
  CHECK(ctx.validationMessages().empty());
}
