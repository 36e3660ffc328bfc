#pragma once
// Saved `cogstereo bench` JSON files side by side (two drivers, two devices, two commits): every
// figure of each, with its ratio to the first file's. Files of one kind: model, peaks, model A/B
// or kernels.
#include <cstdio>
#include <string>
#include <vector>

namespace cogstereo::bench {

// Throws cogstereo::Error naming a file that is unreadable, not a bench JSON, or of another kind
// than the first.
void printComparison(std::FILE* out, const std::vector<std::string>& jsonPaths);

}  // namespace cogstereo::bench
