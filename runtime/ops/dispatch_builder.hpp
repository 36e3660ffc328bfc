#pragma once
// Builds a KernelDispatch by the names its shader declares, checked against the shader's
// reflected SPIR-V (vk/shader_interface.hpp) instead of positional word lists:
//
//   k.dispatches.push_back(DispatchBuilder(vk::Shader::avg_pool, node.name)
//                              .spec({{"KERNEL", a.kernel}, {"STRIDE", a.stride}})
//                              .push({{"inH", x.h}, {"inW", x.w}})
//                              .read(tensor(node.inputs[0]))
//                              .write(tensor(node.output))
//                              .texelBlocks(total, *options.device)
//                              .build());
//
// A name the shader lacks, a value outside its GLSL type, a push member left unset or set
// twice, or a binding whose count or kind differs from the shader's is an error naming the
// node, the shader and what it declares. Unset specialization constants keep their defaults.
#include <concepts>
#include <initializer_list>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "ops/ops.hpp"
#include "vk/shader_interface.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::ops {

KernelBinding tensor(int id);
KernelBinding prepared(int index);
KernelBinding scratch(int index);

class DispatchBuilder {
 public:
  DispatchBuilder(vk::Shader shader, std::string node);

  // A specialization constant or push member by its GLSL name, with an integer (int, uint or
  // bool in the GLSL) or float value.
  struct Named {
    std::string_view name;
    std::variant<int64_t, float> value;
    Named(std::string_view n, std::integral auto v) : name(n), value(static_cast<int64_t>(v)) {}
    Named(std::string_view n, float v) : name(n), value(v) {}
  };
  DispatchBuilder& spec(std::initializer_list<Named> values);
  DispatchBuilder& push(std::initializer_list<Named> values);
  DispatchBuilder& push(std::string_view name, std::span<const int32_t> vector);  // an ivecN member
  // The next binding, in binding order. read(): a texel or storage buffer the kernel reads;
  // write(): a storage buffer it writes (and may read).
  DispatchBuilder& read(KernelBinding b);
  DispatchBuilder& write(KernelBinding b);
  DispatchBuilder& groups(uint32_t x, uint32_t y = 1, uint32_t z = 1);
  // A 1-D workgroup count folded into x * y within the device's x limit; the shader recombines
  // them with its push member groupsX, which this sets. z is left as given.
  DispatchBuilder& foldedGroups(uint64_t groups, const DeviceInfo& device, uint32_t z = 1);
  // One invocation per item, localSize to a workgroup (sets local_size_x and the fold).
  DispatchBuilder& invocations(int64_t items, uint32_t localSize, const DeviceInfo& device);
  // Blocked elementwise kernels: `total` output texels, each invocation writing PER_INVOCATION
  // of them, 128 invocations to a workgroup (sets local_size_x, PER_INVOCATION, the push member
  // total and the fold).
  DispatchBuilder& texelBlocks(int64_t total, const DeviceInfo& device);
  // GEMM-shaped kernels: mTiles tiles along x, folded into z beyond the device's x limit (the
  // shader unfolds them with its push member zFold, which this sets); yGroups along y; z holds
  // `batches` times the fold.
  DispatchBuilder& tiledGroups(int64_t mTiles, int64_t yGroups, int64_t batches, const DeviceInfo& device);
  KernelDispatch build() const;

 private:
  void setSpec(const Named& v);
  void setPush(const Named& v);
  DispatchBuilder& bind(KernelBinding b, bool write);
  [[noreturn]] void fail(const std::string& what) const;
  const vk::ShaderInterface::SpecConstant& specConstant(std::string_view name, bool floating) const;
  const vk::ShaderInterface::PushMember& member(std::string_view name, bool floating, uint32_t components);
  uint32_t checkedBits(const std::string& what, vk::ScalarType type, int64_t value) const;

  const vk::ShaderInterface& shader_;
  std::string node_;
  KernelDispatch d_;
  std::vector<bool> pushSet_;  // per push member
};

}  // namespace cogstereo::ops
