// Lookups over the generated shader table, and the reflected interfaces, kept once per shader.
#include "vk/shader_registry.hpp"

#include <memory>
#include <mutex>

#include "cogstereo/error.hpp"
#include "vk/shader_interface.hpp"

namespace cogstereo::vk {

std::string_view shaderName(Shader shader) { return shaderTable()[static_cast<size_t>(shader)].name; }

bool shaderBuilt(Shader shader) { return !shaderTable()[static_cast<size_t>(shader)].words.empty(); }

std::span<const uint32_t> shaderWords(Shader shader, Reads reads) {
  if (!shaderBuilt(shader))
    throw Error(ErrorKind::Unsupported, "shader '" + std::string(shaderName(shader)) +
                                            "' is not in this build (its compiler feature was rejected)");
  const ShaderEntry& e = shaderTable()[static_cast<size_t>(shader)];
  return reads == Reads::Texel ? e.words : e.storageWords;
}

const ShaderInterface& shaderInterface(Shader shader, Reads reads) {
  static std::mutex mutex;
  static std::vector<std::unique_ptr<ShaderInterface>> cache(2 * shaderTable().size());
  std::lock_guard lock(mutex);
  auto& slot = cache[2 * static_cast<size_t>(shader) + static_cast<size_t>(reads)];
  if (!slot) slot = std::make_unique<ShaderInterface>(reflectShader(shaderName(shader), shaderWords(shader, reads)));
  return *slot;
}

}  // namespace cogstereo::vk
