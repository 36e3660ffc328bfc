// Shader interfaces reflected from SPIR-V, and the dispatch builder that plans kernels by the
// names the GLSL declares: what it reads, and every mistake it refuses.
#include <doctest/doctest.h>

#include <array>

#include "ops/dispatch_builder.hpp"
#include "test_util.hpp"
#include "vk/shader_interface.hpp"
#include "vk/shader_registry.hpp"

using namespace testutil;
using cogstereo::ops::DispatchBuilder;
using cogstereo::ops::tensor;
namespace vk = cogstereo::vk;

TEST_CASE("a shader's interface is read from its SPIR-V: constants, push members, bindings") {
  const vk::ShaderInterface& si = vk::shaderInterface(vk::Shader::avg_pool);
  CHECK(si.shader == "avg_pool");
  REQUIRE(si.spec.size() == 7);
  CHECK(si.spec[0].name == "local_size_x");
  CHECK(si.spec[1].name == "PER_INVOCATION");
  CHECK(si.spec[1].defaultBits == 8);
  CHECK(si.spec[2].name == "KERNEL");
  CHECK(si.spec[4].name == "PAD");
  CHECK(si.spec[4].id == 4);
  // Each tensor binding's precision flag, at kHalfSpecBase + binding (tensor_io.glsl).
  CHECK(si.spec[5].name == "X_HALF");
  CHECK(si.spec[5].id == vk::kHalfSpecBase);
  CHECK(si.spec[6].name == "y_HALF");
  CHECK(si.spec[6].id == vk::kHalfSpecBase + 1);
  CHECK(si.halfCapable == std::vector<bool>{true, true});
  CHECK(si.pushNames() == "total, inH, inW, outH, outW, groupsX");
  CHECK(si.pushBytes == 24);
  CHECK(si.findPush("outW")->offset == 16);
  CHECK(si.bindings == std::vector<vk::BindingType>{vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer});

  const vk::ShaderInterface& concat = vk::shaderInterface(vk::Shader::concat);
  CHECK(concat.findPush("end")->components == 4);
  CHECK(concat.findPush("end")->type == vk::ScalarType::Int);
  const vk::ShaderInterface& knn = vk::shaderInterface(vk::Shader::lukss_knn);
  CHECK(knn.findSpec("EPS")->type == vk::ScalarType::Float);
  CHECK(knn.findSpec("NON_ANCHOR_KNN")->type == vk::ScalarType::Bool);
  CHECK(knn.halfCapable == std::vector<bool>{false, false, false});  // keys, state, anchor lists: fp32
}

TEST_CASE("every shader of the build reflects, and its push constants fit the 128 bytes every device has") {
  int built = 0;
  for (size_t i = 0; i < vk::shaderTable().size(); ++i) {
    const auto shader = static_cast<vk::Shader>(i);
    if (!vk::shaderBuilt(shader)) continue;
    CAPTURE(std::string(vk::shaderName(shader)));
    const vk::ShaderInterface& si = vk::shaderInterface(shader);
    CHECK(si.pushBytes <= 128);
    CHECK(!si.bindings.empty());
    ++built;
  }
  CHECK(built >= 35);
}

TEST_CASE("the dispatch builder places values where the shader declares them") {
  const DeviceInfo& dev = context().device();
  const auto d = DispatchBuilder(vk::Shader::avg_pool, "pool")
                     .spec({{"KERNEL", 5}})
                     .push({{"outW", 7}, {"total", 100}, {"inH", 1}, {"inW", 2}, {"outH", 3}})
                     .read(tensor(4))
                     .write(tensor(9))
                     .foldedGroups(3, dev)
                     .build();
  CHECK(d.pipeline.shader == vk::Shader::avg_pool);
  std::vector<uint32_t> spec(vk::kHalfSpecBase + 2, 0);  // unset: the GLSL defaults; fp32 bindings
  for (uint32_t id : {0, 4}) spec[id] = 1;
  spec[1] = 8;
  spec[2] = 5;
  spec[3] = 2;
  CHECK(d.pipeline.spec == spec);
  CHECK(d.push == std::vector<uint32_t>{100, 1, 2, 3, 7, 3});
  CHECK(d.pipeline.pushBytes == 24);
  REQUIRE(d.bindings.size() == 2);
  CHECK((d.bindings[0].index == 4 && !d.bindings[0].write));
  CHECK((d.bindings[1].index == 9 && d.bindings[1].write));
  CHECK(d.groups[0] == 3);

  const std::array<int32_t, 4> ends{1, 2, 3, 4};
  DispatchBuilder c(vk::Shader::concat, "cat");
  c.push("end", ends);
  CHECK_THROWS_WITH(c.push("inC4", std::array<int32_t, 2>{1, 2}),
                    "cat: shader 'concat' push constant 'inC4' is an int vector of 4, not what was given");
}

TEST_CASE("the dispatch builder refuses names, types, values and bindings the shader does not declare") {
  auto pool = [] { return DispatchBuilder(vk::Shader::avg_pool, "pool"); };
  CHECK_THROWS_WITH(
      (pool().push({{"inh", 1}})),
      "pool: shader 'avg_pool' has no push constant 'inh' (it has: total, inH, inW, outH, outW, groupsX)");
  CHECK_THROWS_WITH((pool().spec({{"STRIDES", 1}})),
                    "pool: shader 'avg_pool' has no specialization constant 'STRIDES' (it has: local_size_x, "
                    "PER_INVOCATION, KERNEL, STRIDE, PAD, X_HALF, y_HALF)");
  CHECK_THROWS_WITH((pool().push({{"inH", 1.5f}})),
                    "pool: shader 'avg_pool' push constant 'inH' is an int, not what was given");
  CHECK_THROWS_WITH((pool().push({{"inH", int64_t{1} << 31}})),
                    "pool: shader 'avg_pool' push constant 'inH' is an int; 2147483648 does not fit it");
  CHECK_THROWS_WITH((pool().push({{"inH", 1}}).push({{"inH", 2}})),
                    "pool: shader 'avg_pool' push constant 'inH' is set twice");
  CHECK_THROWS_WITH(pool().read(tensor(0)).write(tensor(1)).build(),
                    "pool: shader 'avg_pool' push constant 'total' was not set");
  CHECK_THROWS_WITH(pool().write(tensor(0)),
                    "pool: shader 'avg_pool' binding 0 is a texel buffer, which kernels only read");
  CHECK_THROWS_WITH(pool().read(tensor(0)).read(tensor(1)).read(tensor(2)),
                    "pool: shader 'avg_pool' has 2 bindings; a binding 2 was given");
  CHECK_THROWS_WITH(
      (DispatchBuilder(vk::Shader::lukss_apply, "apply").push({{"pixels", 1}}).push({{"groupsX", 1}}).build()),
      "apply: shader 'lukss_apply' has 3 bindings; 0 were given");
  CHECK_THROWS_WITH((DispatchBuilder(vk::Shader::gru_gates, "gate").spec({{"UPDATE", 2}})),
                    "gate: shader 'gru_gates' specialization constant 'UPDATE' is a bool; 2 does not fit it");
  CHECK_THROWS_WITH((DispatchBuilder(vk::Shader::lukss_knn, "knn").spec({{"EPS", 1}})),
                    "knn: shader 'lukss_knn' specialization constant 'EPS' is a float, not what was given");
}

TEST_CASE("SPIR-V the runtime cannot bind is refused with the shader's name") {
  CHECK_THROWS_WITH(vk::reflectShader("empty", {}), "shader 'empty' not SPIR-V");
  const std::vector<uint32_t> truncated = {0x07230203, 0x00010300, 0, 10, 0, (9u << 16) | 5u};
  CHECK_THROWS_WITH(vk::reflectShader("cut", truncated), "shader 'cut' truncated instruction at word 5");
}
