#include "bench/kernel_report.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "bench/json_out.hpp"
#include "bench/report.hpp"
#include "bench/roofline.hpp"
#include "cogstereo/error.hpp"
#include "weights/json.hpp"

namespace cogstereo::bench {

namespace {

double perSecond(double amount, double ms) { return ms > 0 ? amount / (ms * 1e-3) : 0.0; }

std::string modelList(const std::vector<std::string>& models) {
  std::string s;
  for (const std::string& m : models) s += (s.empty() ? "" : ", ") + m;
  return s;
}

}  // namespace

void printKernels(std::FILE* out, const KernelBenchResult& r, int topKernels) {
  const Roofline roof = Roofline::of(r.peaks);
  double total = 0;
  int calls = 0;
  for (const KernelShape& k : r.kernels) {
    total += k.totalMs;
    calls += k.calls;
  }
  std::fprintf(out, "kernels of %s on %s (%s): %zu unique shapes, %d calls, %.1f ms in all\n",
               modelList(r.models).c_str(), r.device.c_str(), r.driver.c_str(), r.kernels.size(), calls, total);
  printPeaks(out, r.peaks, r.device);
  std::fprintf(out, "roofline: min(%.1f GFLOPS, intensity x %.1f GB/s); 'roof' is the share of it reached\n",
               roof.peakGflops, roof.bandwidthGBps);
  std::fprintf(out, "  %9s %6s %9s %9s %9s %8s %7s  %-18s %-44s %s\n", "total ms", "calls", "ms/call", "GFLOPS", "GB/s",
               "flop/B", "roof", "op", "shaders", "signature");
  const size_t shown = std::min<size_t>(r.kernels.size(), static_cast<size_t>(std::max(0, topKernels)));
  for (size_t i = 0; i < shown; ++i) {
    const KernelShape& k = r.kernels[i];
    std::fprintf(out, "  %9.2f %6d %9.3f %9.2f %9.2f %8.2f %6.1f%%  %-18s %-44s %s\n", k.totalMs, k.calls, k.ms.median,
                 perSecond(k.gflop, k.ms.median), perSecond(k.gbytes, k.ms.median),
                 k.gbytes > 0 ? k.gflop / k.gbytes : 0.0, 100.0 * roof.fraction(k.gflop, k.gbytes, k.ms.median),
                 k.op.c_str(), k.shaders.c_str(), k.signature.c_str());
  }
  if (shown < r.kernels.size()) std::fprintf(out, "  (%zu more; --top N shows more)\n", r.kernels.size() - shown);
}

std::string kernelsJson(const KernelBenchResult& r, const KernelBenchOptions& o) {
  const Roofline roof = Roofline::of(r.peaks);
  std::ostringstream j;
  j << jsonHead("cogstereo bench kernels", r.device, r.driver) << "  \"models\": [";
  for (size_t i = 0; i < r.models.size(); ++i) j << (i ? ", " : "") << json::quote(r.models[i]);
  j << "],\n  \"settings\": " << settingsJson(o.shape, o.warmup, o.reps, o.compile)
    << ",\n  \"filter\": " << json::quote(o.filter) << ",\n  \"peaks\": " << peaksJson(r.peaks, r.device, r.driver)
    << ",\n  \"kernels\": [";
  for (size_t i = 0; i < r.kernels.size(); ++i) {
    const KernelShape& k = r.kernels[i];
    j << (i ? ",\n    " : "\n    ") << "{\"op\": " << json::quote(k.op) << ", \"shaders\": " << json::quote(k.shaders)
      << ", \"signature\": " << json::quote(k.signature) << ", \"models\": [";
    for (size_t m = 0; m < k.models.size(); ++m) j << (m ? ", " : "") << json::quote(k.models[m]);
    j << "], \"example_node\": " << json::quote(k.exampleNode) << ", \"calls\": " << k.calls
      << ", \"ms_per_call\": " << summaryJson(k.ms) << ", \"total_ms\": " << jsonNumber(k.totalMs)
      << ", \"gflop\": " << jsonNumber(k.gflop) << ", \"gbytes\": " << jsonNumber(k.gbytes)
      << ", \"roofline_fraction\": " << jsonNumber(roof.fraction(k.gflop, k.gbytes, k.ms.median)) << "}";
  }
  j << "]\n}\n";
  return j.str();
}

void writeKernelsCsv(const std::string& path, const KernelBenchResult& r) {
  const Roofline roof = Roofline::of(r.peaks);
  std::ofstream f(path);
  f << "op,shaders,signature,models,calls,ms_per_call_median,ms_per_call_min,ms_per_call_max,total_ms,gflop,gbytes,"
       "gflops,gbps,roofline_fraction\n";
  for (const KernelShape& k : r.kernels)
    f << k.op << "," << csvField(k.shaders) << "," << csvField(k.signature) << "," << csvField(modelList(k.models))
      << "," << k.calls << "," << jsonNumber(k.ms.median) << "," << jsonNumber(k.ms.min) << "," << jsonNumber(k.ms.max)
      << "," << jsonNumber(k.totalMs) << "," << jsonNumber(k.gflop) << "," << jsonNumber(k.gbytes) << ","
      << jsonNumber(perSecond(k.gflop, k.ms.median)) << "," << jsonNumber(perSecond(k.gbytes, k.ms.median)) << ","
      << jsonNumber(roof.fraction(k.gflop, k.gbytes, k.ms.median)) << "\n";
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

std::vector<NodeTiming> kernelPoints(const KernelBenchResult& r) {
  std::vector<NodeTiming> points;
  for (const KernelShape& k : r.kernels)
    points.push_back({k.shaders + " " + k.signature + " x" + std::to_string(k.calls), k.op, k.ms.median, k.gflop,
                      k.gbytes, k.signature});
  return points;
}

std::vector<GroupTime> kernelFamilies(const KernelBenchResult& r) {
  std::map<std::string, GroupTime> by;
  for (const KernelShape& k : r.kernels) {
    GroupTime& g = by[k.op];
    g.name = k.op;
    g.nodes += k.calls;
    g.ms += k.totalMs;
    g.gflop += k.gflop * k.calls;
    g.gbytes += k.gbytes * k.calls;
  }
  return slowestFirst(by);
}

}  // namespace cogstereo::bench
