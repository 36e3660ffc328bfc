#pragma once
// What every `cogstereo bench` JSON shares: numbers in a fixed format, summaries as objects, and
// the head naming the kind of run, the commit that made it, the device and the driver (what
// --compare reads back).
#include <string>

#include "bench/network.hpp"
#include "bench/stats.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::bench {

std::string jsonNumber(double v);  // %.6g
std::string summaryJson(const Summary& s);
// `{` and the kind, commit, device and driver lines, each ending ",\n".
std::string jsonHead(const std::string& kind, const std::string& device, const std::string& driver);
// The run's settings as an object: image size, iterations, DAv2 input size, warm-up and timed
// runs, and the compile switches ("auto" where the planner chooses).
std::string settingsJson(const NetworkShape& shape, int warmup, int reps, const CompileOptions& compile);
// A CSV field: quoted, with '"' doubled, when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s);

}  // namespace cogstereo::bench
