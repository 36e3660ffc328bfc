// PENDING: this op's test file is not yet a case table.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

std::vector<KernelCase> kernelCasesLukssAnchors() { return {}; }
std::vector<KernelCase> kernelCasesLukssFit() { return {}; }
std::vector<KernelCase> kernelCasesLukssApply() { return {}; }

}  // namespace cogstereo::check
