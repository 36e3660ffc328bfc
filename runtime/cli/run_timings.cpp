#include "cli/run_timings.hpp"

#include <cstdio>
#include <fstream>

#include "cogstereo/error.hpp"

namespace cogstereo::cli {

namespace {

double msSince(std::chrono::steady_clock::time_point& last) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - last).count();
  last = now;
  return ms;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;  // device names hold no control characters
  }
  return out + "\"";
}

std::string fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

void StageClock::iterationDone(int done, RunTimings& timings) {
  // The first submission holds everything up to the first mark: features, volumes, iteration 1.
  timings.stages.push_back({done == 1 ? "start to iteration 1" : "iteration " + std::to_string(done), msSince(last_)});
  marks_ = done;
}

void StageClock::finish(RunTimings& timings) {
  timings.stages.push_back({marks_ == 0 ? "whole run" : "after iteration " + std::to_string(marks_), msSince(last_)});
}

void writeTimingsJson(const std::string& path, const RunTimings& t) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  f << "{\n  \"model\": " << quoted(t.model) << ",\n  \"device\": " << quoted(t.device) << ",\n  \"width\": " << t.width
    << ",\n  \"height\": " << t.height << ",\n  \"iterations\": " << t.iterations
    << ",\n  \"load_compile_ms\": " << fixed(t.loadCompileMs) << ",\n  \"inference_ms\": " << fixed(t.inferenceMs)
    << ",\n  \"stages\": [";
  for (size_t i = 0; i < t.stages.size(); ++i)
    f << (i ? "," : "") << "\n    {\"name\": " << quoted(t.stages[i].first) << ", \"ms\": " << fixed(t.stages[i].second)
      << "}";
  f << "\n  ]\n}\n";
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
}

}  // namespace cogstereo::cli
