#pragma once
// One conformance run from first attempt to final statuses (deqp-runner's order): every case in
// a worker; each failure rerun once, a pass then making it a Flake; on lavapipe the
// reproducible cases again under another LP_NUM_THREADS, whose bits must not change; the output
// hashes compared with (or recorded into) the driver's hash file; then the flakes list and the
// baseline of known failures.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "conformance/expectations.hpp"
#include "conformance/reports.hpp"
#include "conformance/runner.hpp"

namespace cogstereo::conformance {

struct SessionOptions {
  WorkerSetup workers;
  std::vector<std::string> flakes;  // globs
  std::map<std::string, Status> baseline;
  std::optional<std::string> hashFile;  // compared, or with record written
  bool record = false;
  // The LP_NUM_THREADS the reproducible cases rerun under (lavapipe only); 0: no such pass.
  int otherThreadCount = 0;
  std::string driverLine;  // "# <device>, <driver>": the hash file's first line when recorded
};

struct SessionResult {
  std::vector<CaseReport> reports;
  // What the hash comparison could not see: cases the file has no hash for, and whether the file
  // names another device or driver than this run's.
  int unrecordedHashes = 0;
  bool hashesFromOtherDriver = false;
};

SessionResult runSession(const std::vector<const ConformanceCase*>& cases, const SessionOptions& options,
                         const std::function<void(const std::string& phase, int done, int total)>& progress);

}  // namespace cogstereo::conformance
