#pragma once
// The SPIR-V of every shader in shaders/, compiled at build time (cmake/Shaders.cmake).
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace cogstereo::vk {

const std::map<std::string, std::span<const uint32_t>>& embeddedShaders();
// Optional GLSL extensions the build's shader compiler accepted.
const std::vector<std::string>& shaderCompilerFeatures();

}  // namespace cogstereo::vk
