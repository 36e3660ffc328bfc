#pragma once
// Runs conformance cases in worker processes (worker.hpp), so that a case which crashes the
// driver or hangs ends its worker, not the run: the case is reported as Crash or Timeout and a
// fresh worker takes the next one (deqp-runner's model). Cases go to the workers one at a
// time, so a slow case delays no other.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "conformance/cases.hpp"

namespace cogstereo::conformance {

struct WorkerSetup {
  std::string executable;                                // the cogstereo binary
  std::vector<std::string> args;                         // its arguments: "conformance --worker ..."
  std::vector<std::pair<std::string, std::string>> env;  // set in each worker (LP_NUM_THREADS)
  int jobs = 1;                                          // workers at once
  double timeoutSeconds = 60.0;                          // per case, times its timeoutScale
};

// What one attempt at a case gave: the worker's outcome, or Crash or Timeout from the runner.
struct CaseRun {
  CaseOutcome outcome;
  double seconds = 0.0;
};

// One run per case, in the order given. `attempt` (1, 2...) reaches the worker with each case.
// `done` is called after each case with the number finished.
std::vector<CaseRun> runInWorkers(const std::vector<const ConformanceCase*>& cases, int attempt,
                                  const WorkerSetup& setup, const std::function<void(int)>& done = {});

}  // namespace cogstereo::conformance
