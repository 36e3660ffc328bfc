// Device listing, DeviceInfo contents and device choice.
#include <doctest/doctest.h>

#include <cstdlib>

#include "test_util.hpp"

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
