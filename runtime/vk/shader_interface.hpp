#pragma once
// What a compute shader declares, read from its SPIR-V: specialization constants (by name and
// id, with their defaults), push-constant members (by name, offset and type) and the kind of
// each binding. The GLSL is the one declaration of a shader's interface; kernels are planned
// against this reflection, so C++ and GLSL cannot disagree on positions, sizes or kinds.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vk/pipeline.hpp"

namespace cogstereo::vk {

enum class ScalarType { Int, Uint, Float, Bool };

// Specialization ids from here on are the bindings' storage-precision flags (tensor_io.glsl).
constexpr uint32_t kHalfSpecBase = 20;
const char* scalarTypeName(ScalarType t);

struct ShaderInterface {
  struct SpecConstant {
    std::string name;  // the GLSL name; local_size_x/y/z for the workgroup size ids
    uint32_t id = 0;
    ScalarType type = ScalarType::Int;
    uint32_t defaultBits = 0;  // the GLSL default, as the 32 bits specialization data holds
  };
  struct PushMember {
    std::string name;
    uint32_t offset = 0;  // bytes
    ScalarType type = ScalarType::Int;
    uint32_t components = 1;  // 1, or 2..4 for a vector
  };
  std::string shader;
  std::vector<SpecConstant> spec;  // ordered by id
  std::vector<PushMember> push;    // ordered by offset
  uint32_t pushBytes = 0;
  std::vector<BindingType> bindings;  // by binding number, 0..n-1, descriptor set 0
  // Per binding: whether it may hold fp16 texels, i.e. declares the NAME_HALF constant at id
  // kHalfSpecBase + binding (TENSOR_IN / TENSOR_OUT in tensor_io.glsl, not their _F32 forms).
  std::vector<bool> halfCapable;

  const SpecConstant* findSpec(std::string_view name) const;
  const PushMember* findPush(std::string_view name) const;
  std::string specNames() const;  // "A, B, C", for error messages
  std::string pushNames() const;
};

// Throws cogstereo::Error (Unsupported) naming the shader when the SPIR-V uses what the runtime
// cannot bind: several descriptor sets, uniform buffers, storage images, non-contiguous bindings.
ShaderInterface reflectShader(std::string_view shader, std::span<const uint32_t> spirv);

}  // namespace cogstereo::vk
