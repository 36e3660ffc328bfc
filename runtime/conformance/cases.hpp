#pragma once
// The conformance suite's cases: every run of every kernel case (runtime/ops/<op>_cases.cpp,
// the tables ctest's op tests run) under each fill, variant, read path and device profile, the
// dispatch-folding cases, and the model goldens of tests/data. Each case is one line of a
// report, named "<family>.<case>.<fill>.<variant>.<reads>.<profile>" (models:
// "models.<golden>.<check>.<profile>"), and says which of the three checks it makes.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "check/kernel_check.hpp"
#include "conformance/status.hpp"

namespace cogstereo::conformance {

enum class CheckKind {
  Exact,         // data every intermediate of which is exact in fp32: the reference's bits
  Tolerance,     // random data or a model golden: within a bound derived from the arithmetic
  Reproducible,  // two runs, and on lavapipe two thread counts, give the same bits
};
const char* checkKindName(CheckKind kind);

// What one run of a case found: Pass, Fail or Skip (the runner adds the other statuses).
struct CaseOutcome {
  Status status = Status::Pass;
  std::string detail;        // why it failed or was skipped
  check::Comparison errors;  // max abs, max relative and max ulp error over what was compared
  uint64_t hash = 0;         // check::outputHash of the outputs; 0 when nothing ran
};

struct ConformanceCase {
  std::string name;
  std::string family;  // the op's name, "dispatch_folding" or "models"
  CheckKind kind = CheckKind::Exact;
  bool quick = false;         // in the --quick selection
  double timeoutScale = 1.0;  // a model takes many kernels' time
  std::function<CaseOutcome(Context&, const check::Tamper&)> run;
};

// Where the model cases find their data.
struct CaseSource {
  std::string goldenDir;       // tests/data: the PyTorch reference's goldens
  std::string bundledWeights;  // weights/bundled/cogstereo-demo.safetensors
};

// Every case, in a fixed order; throws cogstereo::Error if two share a name.
std::vector<ConformanceCase> conformanceCases(const CaseSource& source);

// The kernel and dispatch-folding cases; the model cases (model_cases.cpp).
void addKernelCases(std::vector<ConformanceCase>& out);
void addModelCases(std::vector<ConformanceCase>& out, const CaseSource& source);

// "Winograd 16->16 @8x8, whole tiles" -> "winograd_16_16_8x8_whole_tiles": lower-case letters,
// digits and 'x' kept, every other run of characters one '_', so names are one shell word.
std::string slug(std::string_view text);

}  // namespace cogstereo::conformance
