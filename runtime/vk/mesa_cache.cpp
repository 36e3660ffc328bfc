#include "vk/mesa_cache.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace cogstereo::vk {

namespace {
bool mesaTrue(const char* name) {
  const char* v = std::getenv(name);
  if (!v) return false;
  std::string s(v);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s == "1" || s == "true" || s == "y" || s == "yes";
}
}  // namespace

bool mesaShaderCacheDisabled() { return mesaTrue("MESA_SHADER_CACHE_DISABLE") || mesaTrue("MESA_GLSL_CACHE_DISABLE"); }

ScopedMesaCacheDir::ScopedMesaCacheDir(const std::filesystem::path& dir) {
  if (const char* v = std::getenv("MESA_SHADER_CACHE_DIR")) before_ = v;
  ::setenv("MESA_SHADER_CACHE_DIR", dir.c_str(), 1);
}

ScopedMesaCacheDir::~ScopedMesaCacheDir() {
  if (before_)
    ::setenv("MESA_SHADER_CACHE_DIR", before_->c_str(), 1);
  else
    ::unsetenv("MESA_SHADER_CACHE_DIR");
}

}  // namespace cogstereo::vk
