#include "check/kernel_cases.hpp"

#include <iterator>

namespace cogstereo::check {

namespace {
using CasesFn = std::vector<KernelCase> (*)();
#define COGSTEREO_KERNEL_CASES(Kind, name, volumes) &kernelCases##Kind,
constexpr CasesFn kCases[] = {COGSTEREO_OPS(COGSTEREO_KERNEL_CASES)};
#undef COGSTEREO_KERNEL_CASES
static_assert(std::size(kCases) == kOpCount);
}  // namespace

std::vector<KernelCase> kernelCases(OpKind op) { return kCases[static_cast<size_t>(op)](); }

}  // namespace cogstereo::check
