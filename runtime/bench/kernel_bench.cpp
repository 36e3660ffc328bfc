#include "bench/kernel_bench.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "cogstereo/error.hpp"
#include "vk/device_info.hpp"

namespace cogstereo::bench {

namespace {

std::string joined(const std::vector<std::string>& names, size_t count) {
  std::string s;
  for (size_t i = 0; i < count; ++i) s += (i ? "+" : "") + names[i];
  return s;
}

}  // namespace

std::string shaderList(const std::vector<std::string>& names) {
  for (size_t period = 1; period < names.size(); ++period) {
    if (names.size() % period) continue;
    bool repeats = true;
    for (size_t i = period; i < names.size() && repeats; ++i) repeats = names[i] == names[i - period];
    if (repeats) return std::to_string(names.size() / period) + "x(" + joined(names, period) + ")";
  }
  return joined(names, names.size());
}

namespace {

// One node of a profiled run, its GPU time over the runs.
struct TimedNode {
  NodeTiming timing;  // of the last run
  std::string shaders;
  std::vector<double> ms;
};

// Every node of the network, timed over `reps` profiled runs after the warm-up.
std::vector<TimedNode> timeNodes(Network& net, int warmup, int reps) {
  for (int i = 0; i < warmup; ++i) net.run();
  std::vector<TimedNode> nodes;
  for (int r = 0; r < reps; ++r) {
    net.run();
    const std::vector<NodeTiming>& t = net.executor().lastTimings();
    if (t.empty()) throw Error(ErrorKind::Unsupported, "no per-node times: the device has no timestamp queries");
    if (nodes.empty())
      for (const NodeTiming& n : t) nodes.push_back({n, shaderList(net.executor().shadersOf(n.node)), {}});
    for (size_t i = 0; i < t.size(); ++i) nodes[i].ms.push_back(t[i].ms);
  }
  return nodes;
}

bool kept(const std::string& filter, const TimedNode& n) {
  return filter.empty() || n.timing.op.find(filter) != std::string::npos || n.shaders.find(filter) != std::string::npos;
}

}  // namespace

KernelBenchResult benchKernels(const KernelBenchOptions& o) {
  if (o.reps < 1 || o.warmup < 0)
    throw Error(ErrorKind::InvalidArgument, "reps must be at least 1 and warm-up runs at least 0");
  // A file's network is named by its metadata, else by the file's name.
  const std::vector<std::string> models =
      o.weights.empty() ? o.models : std::vector<std::string>{std::filesystem::path(o.weights).stem().string()};
  if (models.empty()) throw Error(ErrorKind::InvalidArgument, "no model to take the kernels from");
  Context ctx(o.context);
  KernelBenchResult r;
  r.device = ctx.device().name;
  r.driver = vk::driverDescription(ctx.device());
  CompileOptions profiled = o.compile;
  profiled.profile = true;
  std::map<std::string, size_t> index;  // op | shaders | signature -> kernels
  std::map<size_t, std::vector<double>> medians;
  for (const std::string& model : models) {
    TempDir scratch("kernels");
    const RunWeights w = runWeights(model, o.weights, scratch);
    Network net(ctx, w, o.shape, profiled);
    r.models.push_back(w.model);
    for (const TimedNode& n : timeNodes(net, o.warmup, o.reps)) {
      if (!kept(o.filter, n)) continue;
      const NodeTiming& t = n.timing;
      const std::string key = t.op + "|" + n.shaders + "|" + t.signature;
      auto [it, added] = index.emplace(key, r.kernels.size());
      if (added) r.kernels.push_back({t.op, n.shaders, t.signature, {}, t.node, 0, {}, 0, t.gflop, t.gbytes});
      KernelShape& k = r.kernels[it->second];
      if (std::find(k.models.begin(), k.models.end(), w.model) == k.models.end()) k.models.push_back(w.model);
      ++k.calls;
      const double median = summarize(n.ms).median;
      k.totalMs += median;
      medians[it->second].push_back(median);
    }
  }
  if (r.kernels.empty())
    throw Error(ErrorKind::InvalidArgument, "no kernel's op or shader names contain '" + o.filter + "'");
  for (auto& [i, m] : medians) r.kernels[i].ms = summarize(m);
  std::stable_sort(r.kernels.begin(), r.kernels.end(),
                   [](const KernelShape& a, const KernelShape& b) { return a.totalMs > b.totalMs; });
  r.peaks = measurePeaks(ctx, o.reps);
  return r;
}

}  // namespace cogstereo::bench
