#pragma once
// A conformance run's reports: the terminal summary per family, results.csv (every case),
// failures.csv (the cases that failed, usable as the next run's --baseline), results.json and
// JUnit XML for CI.
#include <cstdio>
#include <string>
#include <vector>

#include "conformance/cases.hpp"

namespace cogstereo::conformance {

struct CaseReport {
  const ConformanceCase* testCase = nullptr;
  Status status = Status::Pass;    // after reruns, the flakes list and the baseline
  Status observed = Status::Pass;  // what the case itself gave: Pass, Fail, Crash, Timeout or Skip
  double seconds = 0.0;
  std::string detail;
  check::Comparison errors;
  uint64_t hash = 0;
};

struct RunInfo {
  std::string device, driver;  // "llvmpipe (LLVM 15.0.6, 256 bits)", "llvmpipe Mesa 22.3.6 ..."
  double seconds = 0.0;
};

void printSummary(std::FILE* out, const std::vector<CaseReport>& reports, const RunInfo& info);
void writeResultsCsv(const std::string& path, const std::vector<CaseReport>& reports);
void writeFailuresCsv(const std::string& path, const std::vector<CaseReport>& reports);
void writeJson(const std::string& path, const std::vector<CaseReport>& reports, const RunInfo& info);
void writeJunit(const std::string& path, const std::vector<CaseReport>& reports, const RunInfo& info);

// Runs a status of which makes the exit status non-zero.
int unexpectedCount(const std::vector<CaseReport>& reports);

}  // namespace cogstereo::conformance
