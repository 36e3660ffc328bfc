// Evaluation results as an aligned table, CSV and JSON, all with the same rows.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "weights/json.hpp"

namespace cogstereo {

namespace {

struct Line {
  std::string scene, region;
  const DisparityMetrics* m;
};

// Each scene's regions, then the mean of every region any scene has; the means live in `means`.
std::vector<Line> lines(const EvalRun& run, std::vector<DisparityMetrics>& means) {
  std::vector<Line> out;
  std::vector<DisparityMetrics> all, noc, occ;
  for (const EvalRow& r : run.rows) {
    out.push_back({r.scene, "all", &r.metrics.all});
    all.push_back(r.metrics.all);
    if (r.metrics.nonOccluded) {
      out.push_back({r.scene, "noc", &*r.metrics.nonOccluded});
      noc.push_back(*r.metrics.nonOccluded);
    }
    if (r.metrics.occluded) {
      out.push_back({r.scene, "occ", &*r.metrics.occluded});
      occ.push_back(*r.metrics.occluded);
    }
  }
  means.reserve(3);  // the Line pointers below must stay valid
  means.push_back(meanMetrics(all));
  out.push_back({"mean", "all", &means.back()});
  if (!noc.empty()) {
    means.push_back(meanMetrics(noc));
    out.push_back({"mean", "noc", &means.back()});
  }
  if (!occ.empty()) {
    means.push_back(meanMetrics(occ));
    out.push_back({"mean", "occ", &means.back()});
  }
  return out;
}

std::string number(double v, const char* empty) {
  if (std::isnan(v)) return empty;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

std::ofstream openForWrite(const std::string& path) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  return f;
}

}  // namespace

std::string formatEvalTable(const EvalRun& run) {
  std::vector<DisparityMetrics> means;
  const std::vector<Line> ls = lines(run, means);
  size_t sceneWidth = 5;
  for (const Line& l : ls) sceneWidth = std::max(sceneWidth, l.scene.size());
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-*s %-6s %10s %8s %8s %8s %8s %8s %8s\n", static_cast<int>(sceneWidth), "scene",
                "region", "pixels", "EPE", "BP-0.5", "BP-1", "BP-2", "BP-3", "D1");
  out += buf;
  for (const Line& l : ls) {
    if (l.scene == "mean" && (&l == &ls.front() || (&l)[-1].scene != "mean"))
      out += std::string(sceneWidth + 72, '-') + "\n";
    std::snprintf(buf, sizeof buf, "%-*s %-6s %10lld %8s %8s %8s %8s %8s %8s\n", static_cast<int>(sceneWidth),
                  l.scene.c_str(), l.region.c_str(), static_cast<long long>(l.m->pixels), number(l.m->epe, "-").c_str(),
                  number(l.m->bad05, "-").c_str(), number(l.m->bad1, "-").c_str(), number(l.m->bad2, "-").c_str(),
                  number(l.m->bad3, "-").c_str(), number(l.m->d1, "-").c_str());
    out += buf;
  }
  return out;
}

void writeEvalCsv(const std::string& path, const EvalRun& run) {
  std::vector<DisparityMetrics> means;
  std::ofstream f = openForWrite(path);
  f << "scene,region,pixels,epe,bp0.5,bp1,bp2,bp3,d1\n";
  for (const Line& l : lines(run, means))
    f << l.scene << ',' << l.region << ',' << l.m->pixels << ',' << number(l.m->epe, "") << ','
      << number(l.m->bad05, "") << ',' << number(l.m->bad1, "") << ',' << number(l.m->bad2, "") << ','
      << number(l.m->bad3, "") << ',' << number(l.m->d1, "") << '\n';
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
}

void writeEvalJson(const std::string& path, const EvalRun& run) {
  std::vector<DisparityMetrics> means;
  const std::vector<Line> ls = lines(run, means);
  std::ofstream f = openForWrite(path);
  f << "{\n  \"dataset\": " << json::quote(run.benchmark) << ",\n  \"model\": " << json::quote(run.model)
    << ",\n  \"device\": " << json::quote(run.device) << ",\n  \"iterations\": " << run.iterations
    << ",\n  \"scenes\": [";
  for (size_t i = 0; i < run.rows.size(); ++i) {
    const EvalRow& r = run.rows[i];
    f << (i ? "," : "") << "\n    {\"scene\": " << json::quote(r.scene) << ", \"width\": " << r.width
      << ", \"height\": " << r.height << ", \"inference_ms\": " << number(r.inferenceMs, "null") << "}";
  }
  f << "\n  ],\n  \"rows\": [";
  for (size_t i = 0; i < ls.size(); ++i) {
    const Line& l = ls[i];
    f << (i ? "," : "") << "\n    {\"scene\": " << json::quote(l.scene) << ", \"region\": " << json::quote(l.region)
      << ", \"pixels\": " << l.m->pixels << ", \"epe\": " << number(l.m->epe, "null")
      << ", \"bp0.5\": " << number(l.m->bad05, "null") << ", \"bp1\": " << number(l.m->bad1, "null")
      << ", \"bp2\": " << number(l.m->bad2, "null") << ", \"bp3\": " << number(l.m->bad3, "null")
      << ", \"d1\": " << number(l.m->d1, "null") << "}";
  }
  f << "\n  ]\n}\n";
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
}

}  // namespace cogstereo
