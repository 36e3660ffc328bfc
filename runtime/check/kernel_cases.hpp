#pragma once
// Every op's kernel cases. Each op defines kernelCases<Kind>() in runtime/ops/<op>_cases.cpp;
// the declarations come from the op list, so an op without cases fails to link.
#include <vector>

#include "check/kernel_check.hpp"
#include "cogstereo/op_list.hpp"

namespace cogstereo::check {

#define COGSTEREO_DECLARE_KERNEL_CASES(Kind, name, volumes) std::vector<KernelCase> kernelCases##Kind();
COGSTEREO_OPS(COGSTEREO_DECLARE_KERNEL_CASES)
#undef COGSTEREO_DECLARE_KERNEL_CASES

std::vector<KernelCase> kernelCases(OpKind op);

}  // namespace cogstereo::check
