#pragma once
// What a run is held against, each a file a driver's CI keeps: a baseline of known failures
// (the failures.csv of an earlier run: "case,status" lines), a list of known flaky cases (one
// glob per line) and the output hashes recorded on the driver ("case,hash" lines). Lines
// starting with '#' and blank lines are comments; a malformed line is an error naming it.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "conformance/status.hpp"

namespace cogstereo::conformance {

std::map<std::string, Status> readBaseline(const std::string& path);
std::vector<std::string> readFlakes(const std::string& path);

struct HashFile {
  std::vector<std::string> comments;  // kept when the file is rewritten: the driver it came from
  std::map<std::string, uint64_t> hashes;
};
HashFile readHashes(const std::string& path);
// A hash as the file and the reports write it: 16 lower-case hex digits.
std::string hashHex(uint64_t hash);  // an absent file is an empty one (for --record)
void writeHashes(const std::string& path, const HashFile& file);

// Whether name matches one of the globs (fnmatch).
bool matchesAny(const std::vector<std::string>& globs, const std::string& name);

}  // namespace cogstereo::conformance
