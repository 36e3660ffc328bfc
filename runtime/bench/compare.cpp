#include "bench/compare.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <utility>

#include "cogstereo/error.hpp"
#include "weights/json.hpp"

namespace cogstereo::bench {

namespace {

struct Saved {
  std::string path, kind, label;
  std::vector<std::pair<std::string, double>> metrics;  // in the order the file's kind gives them
};

// The figures of one saved file, read with the file's name in every error.
class Reader {
 public:
  Reader(const json::Value& root, const std::string& path) : root_(root), path_(path) {}

  double number(const json::Value& v, std::initializer_list<const char*> keys) const {
    const json::Value* at = &v;
    std::string where;
    for (const char* k : keys) {
      where += std::string(where.empty() ? "" : ".") + k;
      at = at->find(k);
      if (!at) throw Error(ErrorKind::InvalidArgument, "'" + path_ + "' has no " + where + ": not a bench JSON");
    }
    if (at->type != json::Value::Type::Number)
      throw Error(ErrorKind::InvalidArgument, "'" + path_ + "': " + where + " is not a number");
    return at->number;
  }
  double number(std::initializer_list<const char*> keys) const { return number(root_, keys); }
  std::string string(const json::Value& v, const char* key) const {
    const json::Value* x = v.find(key);
    return x && x->type == json::Value::Type::String ? x->string : std::string("?");
  }
  const json::Value* object(const char* key) const {
    const json::Value* x = root_.find(key);
    return x && x->type == json::Value::Type::Object ? x : nullptr;
  }
  const std::vector<json::Value>& array(const char* key) const {
    static const std::vector<json::Value> none;
    const json::Value* x = root_.find(key);
    return x && x->type == json::Value::Type::Array ? x->array : none;
  }

 private:
  const json::Value& root_;
  const std::string& path_;
};

void addPeaks(Saved& s, const Reader& r, const json::Value& peaks) {
  const std::pair<const char*, const char*> figures[] = {{"fp32_gflops", "peak fp32 GFLOPS"},
                                                         {"fp16_gflops", "peak fp16 GFLOPS"},
                                                         {"copy_gbps", "peak copy GB/s"},
                                                         {"read_gbps", "peak read GB/s"},
                                                         {"upload_gbps", "upload GB/s"},
                                                         {"download_gbps", "download GB/s"},
                                                         {"empty_dispatch_us", "empty dispatch us"},
                                                         {"submit_to_fence_us", "submit to fence us"}};
  for (const auto& [key, name] : figures)
    if (const json::Value* f = peaks.find(key); f && f->type == json::Value::Type::Object)
      s.metrics.emplace_back(name, r.number(*f, {"median"}));
}

// `first`: the first file's path and kind, which every later file must share.
Saved load(const std::string& path, const Saved* first) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorKind::Io, "cannot read '" + path + "'");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  json::Value v;
  try {
    v = json::parse(text);
  } catch (const Error& e) {
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not JSON: " + e.what());
  }
  const Reader r(v, path);
  Saved s{path, r.string(v, "kind"), "", {}};
  if (first && s.kind != first->kind)
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is " + s.kind + " JSON, '" + first->path + "' " +
                                                first->kind + ": --compare sets one kind side by side");
  const std::string where = r.string(v, "device") + " (" + r.string(v, "commit") + ")";
  if (s.kind == "cogstereo bench model") {
    s.label = r.string(v, "model") + " @ " + where;
    s.metrics = {{"latency median ms", r.number({"latency_ms", "median"})},
                 {"latency min ms", r.number({"latency_ms", "min"})},
                 {"latency p90 ms", r.number({"latency_ms", "p90"})},
                 {"latency max ms", r.number({"latency_ms", "max"})},
                 {"runs per second", r.number({"runs_per_second"})},
                 {"compile cold ms", r.number({"compile_ms", "cold"})},
                 {"compile warm ms", r.number({"compile_ms", "warm"})},
                 {"activations MiB", r.number({"memory_bytes", "activations"}) / 1048576.0},
                 {"weights MiB", r.number({"memory_bytes", "weights"}) / 1048576.0}};
    if (const json::Value* compile = r.object("compile_ms"))
      for (const char* which : {"cold", "warm"})
        if (const json::Value* stages = compile->find(std::string(which) + "_stages"))
          for (const json::Value& g : stages->array)
            s.metrics.emplace_back(std::string("compile ") + which + ": " + r.string(g, "stage") + " ms",
                                   r.number(g, {"ms"}));
    if (const json::Value* peaks = r.object("peaks")) addPeaks(s, r, *peaks);
    for (const json::Value& g : r.array("families"))
      s.metrics.emplace_back("op " + r.string(g, "op") + " ms", r.number(g, {"ms"}));
    for (const json::Value& g : r.array("stages"))
      s.metrics.emplace_back("stage " + r.string(g, "stage") + " ms", r.number(g, {"ms"}));
  } else if (s.kind == "cogstereo bench peaks") {
    s.label = "peaks @ " + where;
    addPeaks(s, r, v);
  } else if (s.kind == "cogstereo bench model ab") {
    s.label = r.string(v, "model") + " " + r.string(v, "switch") + " on/off @ " + where;
    s.metrics = {{"A (on) median ms", r.number({"a_ms", "median"})},
                 {"B (off) median ms", r.number({"b_ms", "median"})},
                 {"B / A median", r.number({"b_over_a", "median"})},
                 {"B / A min", r.number({"b_over_a", "min"})},
                 {"B / A max", r.number({"b_over_a", "max"})}};
  } else if (s.kind == "cogstereo bench kernels") {
    s.label = "kernels @ " + where;
    if (const json::Value* peaks = r.object("peaks")) addPeaks(s, r, *peaks);
    // Rows by op and shape, so that drivers whose planners chose other shaders line up; a shape
    // one file runs with two sets of shaders gets a row for each.
    for (const json::Value& k : r.array("kernels")) {
      std::string name = r.string(k, "op") + " " + r.string(k, "signature") + " ms/call";
      if (std::any_of(s.metrics.begin(), s.metrics.end(), [&](const auto& m) { return m.first == name; }))
        name += " [" + r.string(k, "shaders") + "]";
      s.metrics.emplace_back(name, r.number(k, {"ms_per_call", "median"}));
    }
  } else {
    throw Error(ErrorKind::InvalidArgument,
                "'" + path + "' is not the JSON of cogstereo bench model, peaks or kernels");
  }
  return s;
}

}  // namespace

void printComparison(std::FILE* out, const std::vector<std::string>& paths) {
  if (paths.size() < 2) throw Error(ErrorKind::InvalidArgument, "--compare needs two JSON files or more");
  std::vector<Saved> runs;
  for (const std::string& p : paths) runs.push_back(load(p, runs.empty() ? nullptr : &runs.front()));
  for (size_t i = 0; i < runs.size(); ++i)
    std::fprintf(out, "[%zu] %s: %s\n", i + 1, runs[i].path.c_str(), runs[i].label.c_str());
  // Every figure any run has, the first run's first.
  std::vector<std::string> rows;
  size_t width = 20;
  for (const Saved& s : runs)
    for (const auto& [name, value] : s.metrics)
      if (std::find(rows.begin(), rows.end(), name) == rows.end()) {
        rows.push_back(name);
        width = std::max(width, name.size());
      }
  const auto find = [](const Saved& s, const std::string& name) -> const double* {
    for (const auto& [n, v] : s.metrics)
      if (n == name) return &v;
    return nullptr;
  };
  const int w = static_cast<int>(width);
  std::fprintf(out, "%-*s", w, "");
  for (size_t i = 0; i < runs.size(); ++i)
    std::fprintf(out, i ? " %12s %7s" : " %12s", ("[" + std::to_string(i + 1) + "]").c_str(), "ratio");
  std::fputc('\n', out);
  for (const std::string& name : rows) {
    std::fprintf(out, "%-*s", w, name.c_str());
    const double* first = find(runs[0], name);
    for (size_t i = 0; i < runs.size(); ++i) {
      const double* v = find(runs[i], name);
      if (!v) {
        std::fprintf(out, i ? " %12s %7s" : " %12s", "-", "");
        continue;
      }
      std::fprintf(out, " %12.2f", *v);
      if (i == 0) continue;
      if (first && *first != 0)
        std::fprintf(out, " %6.2fx", *v / *first);
      else
        std::fprintf(out, " %7s", "");
    }
    std::fputc('\n', out);
  }
}

}  // namespace cogstereo::bench
