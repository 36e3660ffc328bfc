#pragma once
// Mesa's on-disk shader cache, as its environment variables set it: where lavapipe keeps the
// machine code it compiles at a pipeline's first dispatch (docs/lavapipe.md §7).
#include <filesystem>
#include <optional>
#include <string>

namespace cogstereo::vk {

// MESA_SHADER_CACHE_DISABLE (or the older MESA_GLSL_CACHE_DISABLE) set to what Mesa reads as
// true: 1, true, y or yes, in any case.
bool mesaShaderCacheDisabled();

// Points MESA_SHADER_CACHE_DIR at `dir` while alive (Mesa reads it when a device is created),
// then restores what was there.
class ScopedMesaCacheDir {
 public:
  explicit ScopedMesaCacheDir(const std::filesystem::path& dir);
  ~ScopedMesaCacheDir();
  ScopedMesaCacheDir(const ScopedMesaCacheDir&) = delete;
  ScopedMesaCacheDir& operator=(const ScopedMesaCacheDir&) = delete;

 private:
  std::optional<std::string> before_;
};

}  // namespace cogstereo::vk
