// Bad input gets an Error that names the value and what was expected.
#include <doctest/doctest.h>

#include "graph/binding_limits.hpp"
#include "graph/constant_pool.hpp"
#include "test_util.hpp"
#include "vk/device_profile.hpp"

using namespace testutil;

namespace {
Graph reluGraph(Shape s) {
  Graph g;
  g.output("y", g.activation(g.input("x", s), {Activation::ReLU}, "relu"));
  return g;
}
}  // namespace

TEST_CASE("run() rejects missing, unknown and mis-shaped inputs") {
  Executor exec(context(), reluGraph({1, 3, 4, 5}));
  CHECK_THROWS_WITH(exec.run({}), "input 'x' was not given");
  CHECK_THROWS_WITH(exec.run({{"x", HostTensor({1, 3, 4, 5})}, {"z", HostTensor({1, 1, 1, 1})}}),
                    "unknown input 'z'; the graph's inputs are: x");
  CHECK_THROWS_WITH(exec.run({{"x", HostTensor({1, 3, 5, 4})}}), "input 'x' has shape 1x3x5x4, expected 1x3x4x5");
  HostTensor broken({1, 3, 4, 5});
  broken.data.resize(7);
  CHECK_THROWS_WITH(exec.run({{"x", broken}}), "input 'x' holds 7 values for shape 1x3x4x5");
  // The executor still works after rejected calls.
  CHECK(exec.run({{"x", HostTensor({1, 3, 4, 5}, -1.0f)}}).at("y").data[0] == 0.0f);
}

TEST_CASE("a tensor too large for one binding is rejected at compile, naming tensor and limit") {
  // Planned for the mobile profile, so the limit is the profile's 128 MiB on any driver (a GPU's
  // own may be GiBs). Its reads go through storage buffers there too, so the input is the first
  // binding found too large.
  CompileOptions options;
  options.deviceProfile = DeviceProfile::Mobile;
  const uint64_t limit = cogstereo::vk::profiledDevice(context().device(), DeviceProfile::Mobile).maxStorageBufferRange;
  const int64_t texels = static_cast<int64_t>(limit / 16) + 1;
  const Shape big{1, 4, 1024, (texels + 1023) / 1024};
  try {
    Executor exec(context(), reluGraph(big), options);
    FAIL("compile accepted a tensor larger than maxStorageBufferRange");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Unsupported);
    const std::string msg = e.what();
    CHECK_MESSAGE(msg.find("node 'relu' reads tensor 'x' (" + big.str()) != std::string::npos, msg);
    CHECK_MESSAGE(msg.find(std::to_string(limit) + " (maxStorageBufferRange)") != std::string::npos, msg);
  }
}

TEST_CASE("graph construction errors name the node and the shapes") {
  Graph g;
  auto a = g.input("a", {1, 4, 6, 6});
  auto b = g.input("b", {1, 4, 3, 6});
  CHECK_THROWS_WITH(g.add(a, b, "sum"),
                    "sum: shapes 1x4x6x6 and 1x4x3x6 do not broadcast; each extent of the second must equal the "
                    "first's or be 1");
  CHECK_THROWS_WITH(g.input("a", {1, 1, 1, 1}), "name 'a' is used twice in the graph");
  CHECK_THROWS_WITH(g.input("z", {1, 0, 1, 1}), "input 'z': shape 1x0x1x1 has an extent below 1");
  CHECK_THROWS_WITH(g.activation(TensorRef{42}, {}, "act"), "act: tensor id 42 is not in this graph");
  CHECK_THROWS_WITH(g.conv2d(a, b, std::nullopt, {}, {}, "c"),
                    "c: the weight must be a constant (it is laid out for the kernel at compile)");
  auto w = g.constant("w", HostTensor({1, 1, 1, 1}));
  CHECK_THROWS_WITH(g.output("w", w), "output 'w' is a constant; outputs must be computed");
  g.output("out", a);
  CHECK_THROWS_WITH(g.output("out", b), "output 'out' is declared twice");
  CHECK_THROWS_WITH(HostTensor({1, 2, 2, 2}, std::vector<float>(3)), "tensor of shape 1x2x2x2 needs 8 values, got 3");
}

TEST_CASE("a graph without outputs does not compile") {
  Graph g;
  g.activation(g.input("x", {1, 1, 1, 1}), {});
  CHECK_THROWS_WITH(Executor(context(), g), "the graph declares no outputs; call Graph::output()");
}

TEST_CASE("a workgroup larger than the device allows is refused at compile, naming the shader and the limits") {
  Graph g;
  g.activation(g.input("x", {1, 8, 16, 16}), {Activation::ReLU}, "relu");
  DeviceInfo small = context().device();
  small.maxComputeWorkGroupInvocations = 64;  // elementwise runs 128-invocation workgroups
  std::vector<cogstereo::ops::NodeKernels> kernels{cogstereo::ops::planNode(g, 0, {&small, false})};
  cogstereo::graph::ConstantPool constants;
  constants.add(g, 0, kernels[0]);
  const cogstereo::graph::PrecisionPlan fp32 =
      cogstereo::graph::planPrecision(g, kernels, constants, Precision::FP32, small);
  CHECK_THROWS_WITH(cogstereo::graph::checkBindingLimits(g, kernels, constants, fp32, small),
                    doctest::Contains("node 'relu': shader 'elementwise' runs workgroups of 128x1x1 invocations, but "
                                      "the device allows 64 (maxComputeWorkGroupInvocations)"));
  CHECK_NOTHROW(cogstereo::graph::checkBindingLimits(g, kernels, constants, fp32, context().device()));
}
