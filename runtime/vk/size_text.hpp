#pragma once
// Byte counts as people read them in messages: "12.5 MiB", "2.0 GiB".
#include <cstdint>
#include <cstdio>
#include <string>

namespace cogstereo::vk {

inline std::string sizeText(uint64_t bytes) {
  char s[32];
  if (bytes >= (1ull << 30))
    std::snprintf(s, sizeof s, "%.1f GiB", static_cast<double>(bytes) / double(1ull << 30));
  else
    std::snprintf(s, sizeof s, "%.1f MiB", static_cast<double>(bytes) / double(1ull << 20));
  return s;
}

}  // namespace cogstereo::vk
