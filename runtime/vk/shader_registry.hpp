#pragma once
// The SPIR-V of every shader in shaders/, compiled at build time (cmake/Shaders.cmake), and what
// each one declares (its interface, reflected from the SPIR-V once, on first use).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shader_ids.hpp"

namespace cogstereo::vk {

struct ShaderInterface;

// How a shader variant reads tensors (shaders/include/tensor_io.glsl): uniform texel buffers, or
// storage buffers for bindings larger than maxTexelBufferElements.
enum class Reads : uint32_t { Texel, Storage };

struct ShaderEntry {
  std::string_view name;                   // the file name in shaders/ without .comp
  std::span<const uint32_t> words;         // texel-buffer reads; empty: left out of this build
  std::span<const uint32_t> storageWords;  // the same source, storage-buffer reads
};
// In Shader's order (generated).
std::span<const ShaderEntry> shaderTable();

std::string_view shaderName(Shader shader);
// Whether this build holds the shader (a shader needing a compiler feature may be left out).
bool shaderBuilt(Shader shader);
// Throws cogstereo::Error (Unsupported) for a shader left out of this build.
std::span<const uint32_t> shaderWords(Shader shader, Reads reads = Reads::Texel);
const ShaderInterface& shaderInterface(Shader shader, Reads reads = Reads::Texel);

// Optional GLSL extensions the build's shader compiler accepted.
const std::vector<std::string>& shaderCompilerFeatures();

}  // namespace cogstereo::vk
