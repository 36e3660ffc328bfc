#include "vk/memory_limit.hpp"

#include <cmath>
#include <cstdlib>

#include "cogstereo/error.hpp"

namespace cogstereo::vk {

uint64_t parseByteSize(const std::string& text, const std::string& what) {
  const auto refuse = [&] {
    return Error(ErrorKind::InvalidArgument,
                 what + " '" + text + "' is not a size: expected a positive number of bytes, or one with K, M or G");
  };
  const char* begin = text.c_str();
  char* end = nullptr;
  const double number = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(number) || !(number > 0)) throw refuse();
  std::string unit(end);
  double scale = 1;
  if (!unit.empty() && (unit[0] == 'K' || unit[0] == 'M' || unit[0] == 'G')) {
    scale = unit[0] == 'K' ? 1024.0 : unit[0] == 'M' ? 1024.0 * 1024 : 1024.0 * 1024 * 1024;
    unit.erase(0, 1);
    if (unit == "iB" || unit == "B") unit.clear();
  } else if (unit == "B") {
    unit.clear();
  }
  const double bytes = number * scale;
  // 2^63 bytes is beyond any heap; above it the conversion to uint64_t would be undefined.
  if (!unit.empty() || bytes < 1 || bytes > 9.2e18) throw refuse();
  return static_cast<uint64_t>(bytes);
}

uint64_t effectiveMemoryLimit(uint64_t requested) {
  if (requested) return requested;
  const char* env = std::getenv("COGSTEREO_DEVICE_MEMORY_LIMIT");
  return env && *env ? parseByteSize(env, "COGSTEREO_DEVICE_MEMORY_LIMIT") : 0;
}

}  // namespace cogstereo::vk
