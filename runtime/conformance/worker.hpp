#pragma once
// A conformance worker: the child process the runner starts (cogstereo conformance --worker).
// It opens the device once, then reads case names from standard input, one per line as
// "<name>\t<attempt>", runs each and writes one result line to a pipe. Driver messages go to
// its standard output and error, which the runner keeps in a log, so a crash can be explained.
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "conformance/cases.hpp"

namespace cogstereo::conformance {

// The self-test's injected faults, "<kind>:<glob>[,<kind>:<glob>...]", applied to the cases whose
// names match the glob, inside the case, after its device work: flip (the lowest bit of every
// output's first element, one ulp), flip-once (the same on the first attempt only, so the rerun
// passes), crash (abort) and hang (sleep until killed).
struct Fault {
  enum class Kind { Flip, FlipOnce, Crash, Hang };
  Kind kind;
  std::string glob;
};
std::vector<Fault> parseFaults(const std::string& spec);  // throws cogstereo::Error on a bad spec

// One result as it crosses the pipe.
struct WireResult {
  std::string name;
  CaseOutcome outcome;
  double seconds = 0.0;
};
std::string encodeResult(const WireResult& r);                    // one line, ending in '\n'
std::optional<WireResult> decodeResult(const std::string& line);  // without the '\n'

// Runs until standard input ends; returns the process exit status.
int runWorker(const std::vector<ConformanceCase>& cases, const ContextOptions& contextOptions,
              const std::vector<Fault>& faults, int resultFd);

}  // namespace cogstereo::conformance
