// PENDING: this op's test file is not yet a case table.
#include "check/kernel_cases.hpp"

namespace cogstereo::check {

std::vector<KernelCase> kernelCasesResize() { return {}; }

}  // namespace cogstereo::check
