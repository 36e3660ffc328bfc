#pragma once
// The outputs of `cogstereo bench kernels`: the table (one row per unique kernel shape, most
// total time first), JSON, CSV, and what the roofline picture draws of it.
#include <cstdio>
#include <string>
#include <vector>

#include "bench/groups.hpp"
#include "bench/kernel_bench.hpp"

namespace cogstereo::bench {

void printKernels(std::FILE* out, const KernelBenchResult& r, int topKernels);
std::string kernelsJson(const KernelBenchResult& r, const KernelBenchOptions& o);
void writeKernelsCsv(const std::string& path, const KernelBenchResult& r);

// For rooflineSvg: one point per kernel at its median call, and each op's total time.
std::vector<NodeTiming> kernelPoints(const KernelBenchResult& r);
std::vector<GroupTime> kernelFamilies(const KernelBenchResult& r);

}  // namespace cogstereo::bench
