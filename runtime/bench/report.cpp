#include "bench/report.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <fstream>
#include <sstream>

#include "bench/json_out.hpp"
#include "bench/roofline.hpp"
#include "cogstereo/error.hpp"
#include "weights/json.hpp"

namespace cogstereo::bench {

namespace {

double mib(uint64_t b) { return static_cast<double>(b) / 1048576.0; }

void printGroups(std::FILE* out, const char* title, const std::vector<GroupTime>& groups, double total,
                 const std::optional<Roofline>& roof) {
  std::fprintf(out, "GPU time by %s (profiled run, %.1f ms in all):\n", title, total);
  std::fprintf(out, "  %-34s %6s %10s %6s %9s %9s %9s %8s%s\n", title, "nodes", "ms", "share", "GFLOP", "GFLOPS",
               "GB/s", "flop/B", roof ? "    roof" : "");
  for (const GroupTime& f : groups) {
    std::fprintf(out, "  %-34s %6d %10.2f %5.1f%% %9.3f %9.1f %9.2f %8.2f", f.name.c_str(), f.nodes, f.ms,
                 100.0 * f.ms / total, f.gflop, f.ms > 0 ? f.gflop / (f.ms * 1e-3) : 0.0,
                 f.ms > 0 ? f.gbytes / (f.ms * 1e-3) : 0.0, f.gbytes > 0 ? f.gflop / f.gbytes : 0.0);
    if (roof) std::fprintf(out, " %6.1f%%", 100.0 * roof->fraction(f.gflop, f.gbytes, f.ms));
    std::fputc('\n', out);
  }
}

std::string groupsJson(const std::vector<GroupTime>& groups, const char* key, const std::optional<Peaks>& peaks) {
  std::ostringstream j;
  j << "[";
  for (size_t i = 0; i < groups.size(); ++i) {
    const GroupTime& f = groups[i];
    j << (i ? ",\n    " : "\n    ") << "{\"" << key << "\": " << json::quote(f.name) << ", \"nodes\": " << f.nodes
      << ", \"ms\": " << jsonNumber(f.ms) << ", \"gflop\": " << jsonNumber(f.gflop)
      << ", \"gbytes\": " << jsonNumber(f.gbytes);
    if (peaks) j << ", \"roofline_fraction\": " << jsonNumber(Roofline::of(*peaks).fraction(f.gflop, f.gbytes, f.ms));
    j << "}";
  }
  return j.str() + "]";
}

void printStages(std::FILE* out, const char* which, const std::vector<CompileStage>& stages, const WarmupReport& warmup,
                 size_t pipelines) {
  std::fprintf(out, "  %s, ms:", which);
  for (size_t i = 0; i < stages.size(); ++i)
    std::fprintf(out, "%s %s %.0f", i ? ";" : "", stages[i].name.c_str(), stages[i].ms);
  if (!warmup.dispatched) std::fprintf(out, " (no warm-up dispatches: the driver compiles at pipeline creation)");
  if (warmup.devices)
    std::fprintf(out, " (warm-up helpers: %u device%s compiled %zu of %zu pipelines%s%s)", warmup.devices,
                 warmup.devices == 1 ? "" : "s", warmup.pipelines, pipelines,
                 warmup.failure.empty() ? "" : "; one stopped: ", warmup.failure.c_str());
  std::fputc('\n', out);
}

// The pipelines that cost a compile most, creation and warm-up dispatch together.
void printPipelines(std::FILE* out, const char* which, std::vector<PipelineTiming> pipelines, int top) {
  const auto cost = [](const PipelineTiming& p) { return p.createMs + p.firstDispatchMs; };
  std::sort(pipelines.begin(), pipelines.end(),
            [&](const PipelineTiming& a, const PipelineTiming& b) { return cost(a) > cost(b); });
  pipelines.resize(std::min<size_t>(pipelines.size(), static_cast<size_t>(std::max(0, top))));
  if (pipelines.empty()) return;
  std::fprintf(out, "  %s, the %zu costliest pipelines (ms: create + first dispatch):\n", which, pipelines.size());
  for (const PipelineTiming& p : pipelines)
    std::fprintf(out, "    %8.1f = %7.1f + %8.1f%s  %s\n", cost(p), p.createMs, p.firstDispatchMs,
                 p.onHelper ? " (helper)" : "         ", p.key.c_str());
}

std::string pipelinesJson(const std::vector<PipelineTiming>& pipelines) {
  std::string j = "[";
  for (size_t i = 0; i < pipelines.size(); ++i) {
    const PipelineTiming& p = pipelines[i];
    j += std::string(i ? ", " : "") + "{\"shader\": " + json::quote(p.shader) + ", \"key\": " + json::quote(p.key) +
         ", \"create_ms\": " + jsonNumber(p.createMs) + ", \"first_dispatch_ms\": " + jsonNumber(p.firstDispatchMs) +
         ", \"on_helper\": " + (p.onHelper ? "true" : "false") + "}";
  }
  return j + "]";
}

std::string helpersJson(const WarmupReport& h) {
  return "{\"devices\": " + std::to_string(h.devices) + ", \"pipelines\": " + std::to_string(h.pipelines) +
         ", \"failure\": " + json::quote(h.failure) + "}";
}

std::string stagesJson(const std::vector<CompileStage>& stages) {
  std::string j = "[";
  for (size_t i = 0; i < stages.size(); ++i)
    j += std::string(i ? ", " : "") + "{\"stage\": " + json::quote(stages[i].name) +
         ", \"ms\": " + jsonNumber(stages[i].ms) + "}";
  return j + "]";
}

}  // namespace

void printModel(std::FILE* out, const ModelBenchResult& r, int topNodes) {
  const Summary& l = r.latency;
  std::fprintf(out, "%s on %s (%s)\n", r.model.c_str(), r.device.c_str(), r.driver.c_str());
  std::fprintf(out, "latency over %d runs: min %.1f ms, median %.1f, p90 %.1f, max %.1f (stddev %.1f); %.3f runs/s\n",
               l.count, l.min, l.median, l.p90, l.max, l.stddev, r.runsPerSecond);
  if (const std::string w = spreadWarning(l, "latency"); !w.empty()) std::fprintf(out, "%s\n", w.c_str());
  std::fprintf(out, "compile: %.0f ms with cold caches, %.0f ms warm, %zu pipelines\n", r.compileColdMs,
               r.compileWarmMs, r.pipelines);
  printStages(out, "cold", r.compileColdStages, r.coldWarmup, r.pipelines);
  printStages(out, "warm", r.compileWarmStages, r.warmWarmup, r.pipelines);
  printPipelines(out, "cold", r.coldPipelines, topNodes);
  printPipelines(out, "warm", r.warmPipelines, topNodes);
  const SubmissionLayout& s = r.submission;
  std::fprintf(
      out, "submission: %zu vkQueueSubmit per frame (%s), %zu command buffers, the longest estimated at %.0f ms",
      s.submits, s.timeline ? "timeline semaphore" : "a fence per mark", s.commandBuffers, s.longestEstimateMs);
  if (std::isfinite(s.budgetMs))
    std::fprintf(out, " (budget %.0f ms)\n", s.budgetMs);
  else
    std::fprintf(out, " (no budget on a CPU driver)\n");
  if (r.fp16Arithmetic) std::fprintf(out, "fp16 arithmetic: the GEMM convolutions ran their fp16 twins\n");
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
  printGroups(out, "op family", familyTimes(r.nodes), total, roof);
  printGroups(out, "stage", stageTimes(r.family, r.nodes), total, roof);
  std::vector<NodeTiming> top = r.nodes;
  std::sort(top.begin(), top.end(), [](const NodeTiming& a, const NodeTiming& b) { return a.ms > b.ms; });
  top.resize(std::min<size_t>(top.size(), static_cast<size_t>(std::max(0, topNodes))));
  std::fprintf(out, "%zu slowest nodes:\n", top.size());
  for (const NodeTiming& t : top)
    std::fprintf(out, "  %10.2f ms  %-40s %-20s %9.1f GFLOPS %8.2f GB/s\n", t.ms, t.node.c_str(), t.op.c_str(),
                 t.ms > 0 ? t.gflop / (t.ms * 1e-3) : 0.0, t.ms > 0 ? t.gbytes / (t.ms * 1e-3) : 0.0);
}

std::vector<PeakFigure> peakFigures(const Peaks& p) {
  std::vector<PeakFigure> f{{"fp32_gflops", "fp32 multiply-add", "GFLOPS", p.fp32Gflops}};
  if (p.fp16Gflops) f.push_back({"fp16_gflops", "fp16 multiply-add", "GFLOPS", *p.fp16Gflops});
  f.push_back({"copy_gbps", "device memory, copy (read + write)", "GB/s", p.copyGBps});
  f.push_back({"read_gbps", "device memory, read", "GB/s", p.readGBps});
  f.push_back({"upload_gbps", "upload (staging to device)", "GB/s", p.uploadGBps});
  f.push_back({"download_gbps", "download (device to staging)", "GB/s", p.downloadGBps});
  f.push_back({"empty_dispatch_us", "empty dispatch", "us", p.emptyDispatchUs});
  f.push_back({"submit_to_fence_us", "submit to fence, empty", "us", p.submitToFenceUs});
  return f;
}

void printPeaks(std::FILE* out, const Peaks& p, const std::string& device) {
  std::fprintf(out, "peaks of %s (median of %d; min-max)%s:\n", device.c_str(), p.fp32Gflops.count,
               p.timestamps ? "" : ", wall clock: the device has no timestamp queries");
  bool unsteady = false;
  for (const PeakFigure& f : peakFigures(p)) {
    const bool wide = !spreadWarning(f.summary, f.name).empty();
    unsteady |= wide;
    std::fprintf(out, "  %-34s %10.2f %-6s (%.2f-%.2f)%s\n", f.name.c_str(), f.summary.median, f.unit.c_str(),
                 f.summary.min, f.summary.max, wide ? "  spread over 1.1x" : "");
    if (f.key == "fp32_gflops" && !p.fp16Gflops)
      std::fprintf(out, "  %-34s %10s        (%s)\n", "fp16 multiply-add", "-", p.fp16Missing.c_str());
  }
  if (unsteady)
    std::fprintf(out, "warning: a spread over 1.1x says the machine was not steady: report the range, or rerun\n");
}

std::string peaksJson(const Peaks& p, const std::string& device, const std::string& driver) {
  std::string j = jsonHead("cogstereo bench peaks", device, driver) +
                  "  \"timestamps\": " + (p.timestamps ? "true" : "false") +
                  ",\n  \"fp16_missing\": " + json::quote(p.fp16Missing);
  if (!p.fp16Gflops) j += ",\n  \"fp16_gflops\": null";
  for (const PeakFigure& f : peakFigures(p)) j += ",\n  \"" + f.key + "\": " + summaryJson(f.summary);
  return j + "\n}\n";
}

void writePeaksCsv(const std::string& path, const Peaks& p, const std::string& device, const std::string& driver) {
  std::ofstream f(path);
  f << "device,driver,figure,unit,count,min,median,p90,max,mean,stddev\n";
  for (const PeakFigure& fig : peakFigures(p)) {
    const Summary& s = fig.summary;
    f << csvField(device) << "," << csvField(driver) << "," << fig.name << "," << fig.unit << "," << s.count << ","
      << jsonNumber(s.min) << "," << jsonNumber(s.median) << "," << jsonNumber(s.p90) << "," << jsonNumber(s.max) << ","
      << jsonNumber(s.mean) << "," << jsonNumber(s.stddev) << "\n";
  }
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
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
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + jsonNumber(v[i]);
    return s + "]";
  };
  j << jsonHead("cogstereo bench model ab", r.device, r.driver) << "  \"model\": " << json::quote(r.model)
    << ",\n  \"switch\": " << json::quote(r.switchName)
    << ",\n  \"settings\": " << settingsJson(o.shape, o.warmup, o.reps, o.compile)
    << ",\n  \"a_ms\": " << summaryJson(r.a) << ",\n  \"b_ms\": " << summaryJson(r.b)
    << ",\n  \"b_over_a\": " << summaryJson(r.ratio) << ",\n  \"a_samples_ms\": " << samples(r.aMs)
    << ",\n  \"b_samples_ms\": " << samples(r.bMs) << "\n}\n";
  return j.str();
}

std::string modelJson(const ModelBenchResult& r, const ModelBenchOptions& o) {
  std::ostringstream j;
  j << jsonHead("cogstereo bench model", r.device, r.driver) << "  \"model\": " << json::quote(r.model)
    << ",\n  \"settings\": " << settingsJson(o.shape, o.warmup, o.reps, o.compile)
    << ",\n  \"seeded_weights\": " << (o.weights.empty() ? "true" : "false")
    << ",\n  \"latency_ms\": " << summaryJson(r.latency) << ",\n  \"latency_samples_ms\": [";
  for (size_t i = 0; i < r.latencyMs.size(); ++i) j << (i ? ", " : "") << jsonNumber(r.latencyMs[i]);
  j << "],\n  \"runs_per_second\": " << jsonNumber(r.runsPerSecond)
    << ",\n  \"compile_ms\": {\"cold\": " << jsonNumber(r.compileColdMs)
    << ", \"warm\": " << jsonNumber(r.compileWarmMs) << ", \"pipelines\": " << r.pipelines
    << ", \"cold_stages\": " << stagesJson(r.compileColdStages)
    << ", \"warm_stages\": " << stagesJson(r.compileWarmStages)
    << ", \"cold_warmup_dispatched\": " << (r.coldWarmup.dispatched ? "true" : "false")
    << ", \"warm_warmup_dispatched\": " << (r.warmWarmup.dispatched ? "true" : "false")
    << ", \"cold_warmup_helpers\": " << helpersJson(r.coldWarmup)
    << ", \"warm_warmup_helpers\": " << helpersJson(r.warmWarmup)
    << ", \"cold_pipelines\": " << pipelinesJson(r.coldPipelines)
    << ", \"warm_pipelines\": " << pipelinesJson(r.warmPipelines)
    << "},\n  \"submission\": {\"submits\": " << r.submission.submits
    << ", \"command_buffers\": " << r.submission.commandBuffers
    << ", \"timeline\": " << (r.submission.timeline ? "true" : "false")
    << ", \"budget_ms\": " << jsonNumber(r.submission.budgetMs)
    << ", \"longest_estimate_ms\": " << jsonNumber(r.submission.longestEstimateMs)
    << "},\n  \"fp16_arithmetic\": " << (r.fp16Arithmetic ? "true" : "false")
    << ",\n  \"memory_bytes\": {\"activations\": " << r.activationBytes
    << ", \"activations_unaliased\": " << r.unaliasedActivationBytes << ", \"weights\": " << r.weightBytes
    << "},\n  \"peaks\": " << (r.peaks ? peaksJson(*r.peaks, r.device, r.driver) : "null") << ",\n  \"families\": ";
  j << groupsJson(familyTimes(r.nodes), "op", r.peaks)
    << ",\n  \"stages\": " << groupsJson(stageTimes(r.family, r.nodes), "stage", r.peaks) << ",\n  \"nodes\": [";
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    const NodeTiming& t = r.nodes[i];
    j << (i ? ",\n    " : "\n    ") << "{\"node\": " << json::quote(t.node) << ", \"op\": " << json::quote(t.op)
      << ", \"signature\": " << json::quote(t.signature) << ", \"ms\": " << jsonNumber(t.ms)
      << ", \"gflop\": " << jsonNumber(t.gflop) << ", \"gbytes\": " << jsonNumber(t.gbytes);
    if (r.peaks)
      j << ", \"roofline_fraction\": " << jsonNumber(Roofline::of(*r.peaks).fraction(t.gflop, t.gbytes, t.ms));
    j << "}";
  }
  j << "]\n}\n";
  return j.str();
}

void writeNodesCsv(const std::string& path, const ModelBenchResult& r) {
  std::ofstream f(path);
  f << "node,op,signature,ms,gflop,gbytes,gflops,gbps\n";
  for (const NodeTiming& t : r.nodes)
    f << csvField(t.node) << "," << t.op << "," << csvField(t.signature) << "," << jsonNumber(t.ms) << ","
      << jsonNumber(t.gflop) << "," << jsonNumber(t.gbytes) << ","
      << jsonNumber(t.ms > 0 ? t.gflop / (t.ms * 1e-3) : 0.0) << ","
      << jsonNumber(t.ms > 0 ? t.gbytes / (t.ms * 1e-3) : 0.0) << "\n";
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

}  // namespace cogstereo::bench
