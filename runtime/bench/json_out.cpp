#include "bench/json_out.hpp"

#include <cmath>
#include <cstdio>

#include "git_commit.hpp"
#include "weights/json.hpp"

namespace cogstereo::bench {

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";  // JSON has no infinity or NaN
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

std::string summaryJson(const Summary& s) {
  return "{\"count\": " + std::to_string(s.count) + ", \"min\": " + jsonNumber(s.min) +
         ", \"median\": " + jsonNumber(s.median) + ", \"p90\": " + jsonNumber(s.p90) +
         ", \"max\": " + jsonNumber(s.max) + ", \"mean\": " + jsonNumber(s.mean) +
         ", \"stddev\": " + jsonNumber(s.stddev) + "}";
}

std::string jsonHead(const std::string& kind, const std::string& device, const std::string& driver) {
  return "{\n  \"kind\": " + json::quote(kind) + ",\n  \"commit\": " + json::quote(COGSTEREO_GIT_COMMIT) +
         ",\n  \"device\": " + json::quote(device) + ",\n  \"driver\": " + json::quote(driver) + ",\n";
}

std::string settingsJson(const NetworkShape& shape, int warmup, int reps, const CompileOptions& compile) {
  const auto onOff = [](const std::optional<bool>& v) { return v ? (*v ? "\"on\"" : "\"off\"") : "\"auto\""; };
  return "{\"height\": " + std::to_string(shape.height) + ", \"width\": " + std::to_string(shape.width) +
         ", \"iterations\": " + std::to_string(shape.iterations) +
         ", \"input_size\": " + std::to_string(shape.inputSize) + ", \"warmup\": " + std::to_string(warmup) +
         ", \"reps\": " + std::to_string(reps) + ", \"shared\": " + onOff(compile.useSharedMemory) +
         ", \"winograd\": " + onOff(compile.winograd) +
         ", \"subgroup\": " + (compile.subgroupGemm ? "\"on\"" : "\"off\"") + ", \"command_buffer_ms\": " +
         (compile.commandBufferBudgetMs ? jsonNumber(*compile.commandBufferBudgetMs) : "\"auto\"") +
         ", \"warmup_helpers\": " + (compile.warmupHelpers ? std::to_string(*compile.warmupHelpers) : "\"auto\"") +
         ", \"precision\": \"" + precisionName(compile.precision) +
         "\", \"fp16_arithmetic\": " + onOff(compile.fp16Arithmetic) + "}";
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace cogstereo::bench
