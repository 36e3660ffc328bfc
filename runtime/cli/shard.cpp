#include "cli/shard.hpp"

#include "cli/args.hpp"

namespace cogstereo::cli {

Shard parseShard(const std::string& text) {
  auto bad = [&] {
    return UsageError{"--shard must be I/N with 0 <= I < N (shard I of N, counted from 0), got '" + text + "'"};
  };
  const size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad();
  auto whole = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) throw bad();
    return std::stoi(s);
  };
  const Shard s{whole(text.substr(0, slash)), whole(text.substr(slash + 1))};
  if (s.count < 1 || s.index >= s.count) throw bad();
  return s;
}

}  // namespace cogstereo::cli
