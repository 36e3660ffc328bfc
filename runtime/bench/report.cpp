#include "bench/report.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

#include "bench/roofline.hpp"
#include "cogstereo/error.hpp"
#include "git_commit.hpp"
#include "weights/json.hpp"

namespace cogstereo::bench {

namespace {

std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

std::string summaryJson(const Summary& s) {
  return "{\"count\": " + std::to_string(s.count) + ", \"min\": " + num(s.min) + ", \"median\": " + num(s.median) +
         ", \"p90\": " + num(s.p90) + ", \"max\": " + num(s.max) + ", \"mean\": " + num(s.mean) +
         ", \"stddev\": " + num(s.stddev) + "}";
}

double mib(uint64_t b) { return static_cast<double>(b) / 1048576.0; }

}  // namespace

std::vector<FamilyTime> familyTimes(const std::vector<NodeTiming>& nodes) {
  std::map<std::string, FamilyTime> by;
  for (const NodeTiming& t : nodes) {
    FamilyTime& f = by[t.op];
    f.op = t.op;
    ++f.nodes;
    f.ms += t.ms;
    f.gflop += t.gflop;
    f.gbytes += t.gbytes;
  }
  std::vector<FamilyTime> out;
  for (auto& [op, f] : by) out.push_back(f);
  std::sort(out.begin(), out.end(), [](const FamilyTime& a, const FamilyTime& b) { return a.ms > b.ms; });
  return out;
}

void printModel(std::FILE* out, const ModelBenchResult& r, int topNodes) {
  const Summary& l = r.latency;
  std::fprintf(out, "%s on %s (%s)\n", r.model.c_str(), r.device.c_str(), r.driver.c_str());
  std::fprintf(out, "latency over %d runs: min %.1f ms, median %.1f, p90 %.1f, max %.1f (stddev %.1f); %.3f runs/s\n",
               l.count, l.min, l.median, l.p90, l.max, l.stddev, r.runsPerSecond);
  if (const std::string w = spreadWarning(l, "latency"); !w.empty()) std::fprintf(out, "%s\n", w.c_str());
  std::fprintf(out, "compile: %.0f ms with cold caches, %.0f ms warm\n", r.compileColdMs, r.compileWarmMs);
  std::fprintf(out, "device memory: activations %.1f MiB (%.1f MiB unaliased) + weights %.1f MiB\n",
               mib(r.activationBytes), mib(r.unaliasedActivationBytes), mib(r.weightBytes));
  if (r.nodes.empty()) {
    std::fprintf(out, "no per-node times: the device has no timestamp queries\n");
    return;
  }
  double total = 0;
  for (const NodeTiming& t : r.nodes) total += t.ms;
  std::optional<Roofline> roof;
  if (r.peaks) {
    printPeaks(out, *r.peaks, r.device);
    roof = Roofline::of(*r.peaks);
    std::fprintf(out, "roofline: min(%.1f GFLOPS, intensity x %.1f GB/s); 'roof' is the share of it reached\n",
                 roof->peakGflops, roof->bandwidthGBps);
  }
  std::fprintf(out, "GPU time by op family (profiled run, %.1f ms in all):\n", total);
  std::fprintf(out, "  %-22s %6s %10s %6s %9s %9s %9s %8s%s\n", "op", "nodes", "ms", "share", "GFLOP", "GFLOPS", "GB/s",
               "flop/B", roof ? "    roof" : "");
  for (const FamilyTime& f : familyTimes(r.nodes)) {
    std::fprintf(out, "  %-22s %6d %10.2f %5.1f%% %9.3f %9.1f %9.2f %8.2f", f.op.c_str(), f.nodes, f.ms,
                 100.0 * f.ms / total, f.gflop, f.ms > 0 ? f.gflop / (f.ms * 1e-3) : 0.0,
                 f.ms > 0 ? f.gbytes / (f.ms * 1e-3) : 0.0, f.gbytes > 0 ? f.gflop / f.gbytes : 0.0);
    if (roof) std::fprintf(out, " %6.1f%%", 100.0 * roof->fraction(f.gflop, f.gbytes, f.ms));
    std::fputc('\n', out);
  }
  std::vector<NodeTiming> top = r.nodes;
  std::sort(top.begin(), top.end(), [](const NodeTiming& a, const NodeTiming& b) { return a.ms > b.ms; });
  top.resize(std::min<size_t>(top.size(), static_cast<size_t>(std::max(0, topNodes))));
  std::fprintf(out, "%zu slowest nodes:\n", top.size());
  for (const NodeTiming& t : top)
    std::fprintf(out, "  %10.2f ms  %-40s %-20s %9.1f GFLOPS %8.2f GB/s\n", t.ms, t.node.c_str(), t.op.c_str(),
                 t.ms > 0 ? t.gflop / (t.ms * 1e-3) : 0.0, t.ms > 0 ? t.gbytes / (t.ms * 1e-3) : 0.0);
}

void printPeaks(std::FILE* out, const Peaks& p, const std::string& device) {
  std::fprintf(out, "peaks of %s (median of %d; min-max)%s:\n", device.c_str(), p.fp32Gflops.count,
               p.timestamps ? "" : ", wall clock: the device has no timestamp queries");
  bool unsteady = false;
  const auto row = [&](const char* name, const Summary& s, const char* unit) {
    const bool wide = !spreadWarning(s, name).empty();
    unsteady |= wide;
    std::fprintf(out, "  %-34s %10.2f %-6s (%.2f-%.2f)%s\n", name, s.median, unit, s.min, s.max,
                 wide ? "  spread over 1.1x" : "");
  };
  row("fp32 multiply-add", p.fp32Gflops, "GFLOPS");
  row("device memory, copy (read + write)", p.copyGBps, "GB/s");
  row("device memory, read", p.readGBps, "GB/s");
  row("upload (staging to device)", p.uploadGBps, "GB/s");
  row("download (device to staging)", p.downloadGBps, "GB/s");
  row("empty dispatch", p.emptyDispatchUs, "us");
  row("submit to fence, empty", p.submitToFenceUs, "us");
  if (unsteady)
    std::fprintf(out, "warning: a spread over 1.1x says the machine was not steady: report the range, or rerun\n");
}

std::string peaksJson(const Peaks& p, const std::string& device, const std::string& driver) {
  return "{\n  \"kind\": \"cogstereo bench peaks\",\n  \"commit\": " + json::quote(COGSTEREO_GIT_COMMIT) +
         ",\n  \"device\": " + json::quote(device) + ",\n  \"driver\": " + json::quote(driver) +
         ",\n  \"timestamps\": " + (p.timestamps ? "true" : "false") +
         ",\n  \"fp32_gflops\": " + summaryJson(p.fp32Gflops) + ",\n  \"copy_gbps\": " + summaryJson(p.copyGBps) +
         ",\n  \"read_gbps\": " + summaryJson(p.readGBps) + ",\n  \"upload_gbps\": " + summaryJson(p.uploadGBps) +
         ",\n  \"download_gbps\": " + summaryJson(p.downloadGBps) +
         ",\n  \"empty_dispatch_us\": " + summaryJson(p.emptyDispatchUs) +
         ",\n  \"submit_to_fence_us\": " + summaryJson(p.submitToFenceUs) + "\n}\n";
}

void printAb(std::FILE* out, const AbResult& r) {
  std::fprintf(out, "%s on %s (%s): %s on (A) against off (B), alternated over %d pairs\n", r.model.c_str(),
               r.device.c_str(), r.driver.c_str(), r.switchName.c_str(), r.ratio.count);
  std::fprintf(out, "  A: median %.1f ms (%.1f-%.1f)\n", r.a.median, r.a.min, r.a.max);
  std::fprintf(out, "  B: median %.1f ms (%.1f-%.1f)\n", r.b.median, r.b.min, r.b.max);
  std::fprintf(out, "  B / A, pair by pair: median %.3f (%.3f-%.3f)\n", r.ratio.median, r.ratio.min, r.ratio.max);
  for (const std::string& w : {spreadWarning(r.a, "A's latency"), spreadWarning(r.b, "B's latency")})
    if (!w.empty()) std::fprintf(out, "%s\n", w.c_str());
}

std::string abJson(const AbResult& r, const ModelBenchOptions& o) {
  std::ostringstream j;
  const auto samples = [&](const std::vector<double>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
  };
  j << "{\n  \"kind\": \"cogstereo bench model ab\",\n  \"commit\": " << json::quote(COGSTEREO_GIT_COMMIT)
    << ",\n  \"device\": " << json::quote(r.device) << ",\n  \"driver\": " << json::quote(r.driver)
    << ",\n  \"model\": " << json::quote(r.model) << ",\n  \"switch\": " << json::quote(r.switchName)
    << ",\n  \"settings\": {\"height\": " << o.height << ", \"width\": " << o.width
    << ", \"iterations\": " << o.iterations << ", \"input_size\": " << o.inputSize << ", \"warmup\": " << o.warmup
    << ", \"reps\": " << o.reps << "},\n  \"a_ms\": " << summaryJson(r.a) << ",\n  \"b_ms\": " << summaryJson(r.b)
    << ",\n  \"b_over_a\": " << summaryJson(r.ratio) << ",\n  \"a_samples_ms\": " << samples(r.aMs)
    << ",\n  \"b_samples_ms\": " << samples(r.bMs) << "\n}\n";
  return j.str();
}

std::string modelJson(const ModelBenchResult& r, const ModelBenchOptions& o) {
  std::ostringstream j;
  j << "{\n  \"kind\": \"cogstereo bench model\",\n  \"commit\": " << json::quote(COGSTEREO_GIT_COMMIT)
    << ",\n  \"device\": " << json::quote(r.device) << ",\n  \"driver\": " << json::quote(r.driver)
    << ",\n  \"model\": " << json::quote(r.model) << ",\n  \"settings\": {\"height\": " << o.height
    << ", \"width\": " << o.width << ", \"iterations\": " << o.iterations << ", \"input_size\": " << o.inputSize
    << ", \"warmup\": " << o.warmup << ", \"reps\": " << o.reps
    << ", \"seeded_weights\": " << (o.weights.empty() ? "true" : "false")
    << "},\n  \"latency_ms\": " << summaryJson(r.latency) << ",\n  \"latency_samples_ms\": [";
  for (size_t i = 0; i < r.latencyMs.size(); ++i) j << (i ? ", " : "") << num(r.latencyMs[i]);
  j << "],\n  \"runs_per_second\": " << num(r.runsPerSecond)
    << ",\n  \"compile_ms\": {\"cold\": " << num(r.compileColdMs) << ", \"warm\": " << num(r.compileWarmMs)
    << "},\n  \"memory_bytes\": {\"activations\": " << r.activationBytes
    << ", \"activations_unaliased\": " << r.unaliasedActivationBytes << ", \"weights\": " << r.weightBytes
    << "},\n  \"peaks\": " << (r.peaks ? peaksJson(*r.peaks, r.device, r.driver) : "null") << ",\n  \"families\": [";
  const auto families = familyTimes(r.nodes);
  for (size_t i = 0; i < families.size(); ++i) {
    const FamilyTime& f = families[i];
    j << (i ? ",\n    " : "\n    ") << "{\"op\": " << json::quote(f.op) << ", \"nodes\": " << f.nodes
      << ", \"ms\": " << num(f.ms) << ", \"gflop\": " << num(f.gflop) << ", \"gbytes\": " << num(f.gbytes);
    if (r.peaks) j << ", \"roofline_fraction\": " << num(Roofline::of(*r.peaks).fraction(f.gflop, f.gbytes, f.ms));
    j << "}";
  }
  j << "],\n  \"nodes\": [";
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    const NodeTiming& t = r.nodes[i];
    j << (i ? ",\n    " : "\n    ") << "{\"node\": " << json::quote(t.node) << ", \"op\": " << json::quote(t.op)
      << ", \"ms\": " << num(t.ms) << ", \"gflop\": " << num(t.gflop) << ", \"gbytes\": " << num(t.gbytes);
    if (r.peaks) j << ", \"roofline_fraction\": " << num(Roofline::of(*r.peaks).fraction(t.gflop, t.gbytes, t.ms));
    j << "}";
  }
  j << "]\n}\n";
  return j.str();
}

void writeNodesCsv(const std::string& path, const ModelBenchResult& r) {
  std::ofstream f(path);
  f << "node,op,ms,gflop,gbytes,gflops,gbps\n";
  for (const NodeTiming& t : r.nodes)
    f << t.node << "," << t.op << "," << num(t.ms) << "," << num(t.gflop) << "," << num(t.gbytes) << ","
      << num(t.ms > 0 ? t.gflop / (t.ms * 1e-3) : 0.0) << "," << num(t.ms > 0 ? t.gbytes / (t.ms * 1e-3) : 0.0) << "\n";
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

namespace {

struct Saved {
  std::string path, label;
  std::map<std::string, double> metrics;  // in the order rows() gives
};

double numberAt(const json::Value& v, std::initializer_list<const char*> keys, const std::string& path) {
  const json::Value* at = &v;
  std::string where;
  for (const char* k : keys) {
    where += std::string(where.empty() ? "" : ".") + k;
    at = at->find(k);
    if (!at) throw Error(ErrorKind::InvalidArgument, "'" + path + "' has no " + where + ": not a bench model JSON");
  }
  if (at->type != json::Value::Type::Number)
    throw Error(ErrorKind::InvalidArgument, "'" + path + "': " + where + " is not a number");
  return at->number;
}

Saved load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorKind::Io, "cannot read '" + path + "'");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  json::Value v;
  try {
    v = json::parse(text);
  } catch (const Error& e) {
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not JSON: " + e.what());
  }
  const json::Value* kind = v.find("kind");
  if (!kind || kind->string != "cogstereo bench model")
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not the JSON of cogstereo bench model");
  Saved s;
  s.path = path;
  const auto str = [&](const char* k) {
    const json::Value* x = v.find(k);
    return x ? x->string : std::string("?");
  };
  s.label = str("model") + " @ " + str("device") + " (" + str("commit") + ")";
  s.metrics["latency median ms"] = numberAt(v, {"latency_ms", "median"}, path);
  s.metrics["latency min ms"] = numberAt(v, {"latency_ms", "min"}, path);
  s.metrics["latency p90 ms"] = numberAt(v, {"latency_ms", "p90"}, path);
  s.metrics["latency max ms"] = numberAt(v, {"latency_ms", "max"}, path);
  s.metrics["runs per second"] = numberAt(v, {"runs_per_second"}, path);
  s.metrics["compile cold ms"] = numberAt(v, {"compile_ms", "cold"}, path);
  s.metrics["compile warm ms"] = numberAt(v, {"compile_ms", "warm"}, path);
  s.metrics["activations MiB"] = numberAt(v, {"memory_bytes", "activations"}, path) / 1048576.0;
  s.metrics["weights MiB"] = numberAt(v, {"memory_bytes", "weights"}, path) / 1048576.0;
  if (const json::Value* peaks = v.find("peaks"); peaks && peaks->type == json::Value::Type::Object) {
    s.metrics["peak fp32 GFLOPS"] = numberAt(*peaks, {"fp32_gflops", "median"}, path);
    s.metrics["peak copy GB/s"] = numberAt(*peaks, {"copy_gbps", "median"}, path);
  }
  if (const json::Value* families = v.find("families"))
    for (const json::Value& f : families->array)
      if (const json::Value* op = f.find("op")) s.metrics["op " + op->string + " ms"] = numberAt(f, {"ms"}, path);
  return s;
}

}  // namespace

void printComparison(std::FILE* out, const std::vector<std::string>& paths) {
  if (paths.size() < 2) throw Error(ErrorKind::InvalidArgument, "--compare needs two JSON files or more");
  std::vector<Saved> runs;
  for (const std::string& p : paths) runs.push_back(load(p));
  for (size_t i = 0; i < runs.size(); ++i)
    std::fprintf(out, "[%zu] %s: %s\n", i + 1, runs[i].path.c_str(), runs[i].label.c_str());
  std::fprintf(out, "%-34s", "");
  for (size_t i = 0; i < runs.size(); ++i)
    std::fprintf(out, i ? " %12s %7s" : " %12s", ("[" + std::to_string(i + 1) + "]").c_str(), "ratio");
  std::fputc('\n', out);
  // Every metric any run has, those of the first run first.
  std::vector<std::string> rows;
  for (const Saved& s : runs)
    for (const auto& [name, value] : s.metrics)
      if (std::find(rows.begin(), rows.end(), name) == rows.end()) rows.push_back(name);
  std::stable_partition(rows.begin(), rows.end(), [](const std::string& n) { return n.rfind("op ", 0) != 0; });
  for (const std::string& name : rows) {
    std::fprintf(out, "%-34s", name.c_str());
    const auto first = runs[0].metrics.find(name);
    for (size_t i = 0; i < runs.size(); ++i) {
      const auto it = runs[i].metrics.find(name);
      if (it == runs[i].metrics.end()) {
        std::fprintf(out, i ? " %12s %7s" : " %12s", "-", "");
        continue;
      }
      std::fprintf(out, " %12.2f", it->second);
      if (i == 0) continue;
      if (first != runs[0].metrics.end() && first->second != 0)
        std::fprintf(out, " %6.2fx", it->second / first->second);
      else
        std::fprintf(out, " %7s", "");
    }
    std::fputc('\n', out);
  }
}

}  // namespace cogstereo::bench
