// PENDING: this op's test file is not yet a case table.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

std::vector<KernelCase> kernelCasesActivation() { return {}; }
std::vector<KernelCase> kernelCasesBinary() { return {}; }

}  // namespace cogstereo::check
