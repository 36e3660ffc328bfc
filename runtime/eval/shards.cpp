// The results directory of a sharded evaluation: per-scene records at full precision (%.17g
// reads back to the same double), per-shard summaries, and their merge into one EvalRun.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cogstereo/error.hpp"
#include "cogstereo/eval_shards.hpp"
#include "cogstereo/io.hpp"
#include "weights/json.hpp"

namespace cogstereo {

namespace {

namespace fs = std::filesystem;

std::string exact(double v) {
  if (std::isnan(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string metricsJson(const DisparityMetrics& m) {
  return "{\"pixels\": " + std::to_string(m.pixels) + ", \"epe\": " + exact(m.epe) + ", \"bp0.5\": " + exact(m.bad05) +
         ", \"bp1\": " + exact(m.bad1) + ", \"bp2\": " + exact(m.bad2) + ", \"bp3\": " + exact(m.bad3) +
         ", \"d1\": " + exact(m.d1) + "}";
}

std::string keyJson(const EvalRunKey& key, const std::string& device) {
  return "\"dataset\": " + json::quote(key.dataset) + ", \"model\": " + json::quote(key.model) +
         ", \"setup\": " + json::quote(key.setup) + ", \"device\": " + json::quote(device) +
         ", \"iterations\": " + std::to_string(key.iterations) + ", \"scenes_total\": " + std::to_string(key.scenes);
}

json::Value readJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(ErrorKind::Io, "cannot read '" + path + "'");
  std::stringstream text;
  text << f.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const Error& e) {
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not JSON: " + e.what());
  }
}

// The fields of a record or summary, each an Error naming the file when missing or mistyped.
struct Reader {
  const json::Value& v;
  const std::string& path;
  const json::Value& field(const std::string& name, json::Value::Type type) const {
    const json::Value* f = v.find(name);
    if (!f || (f->type != type && !(type == json::Value::Type::Number && f->type == json::Value::Type::Null)))
      throw Error(ErrorKind::InvalidArgument, "'" + path + "' has no valid \"" + name + "\"");
    return *f;
  }
  std::string string(const std::string& name) const { return field(name, json::Value::Type::String).string; }
  int64_t integer(const std::string& name) const {
    const json::Value& f = field(name, json::Value::Type::Number);
    if (!f.isInteger) throw Error(ErrorKind::InvalidArgument, "'" + path + "': \"" + name + "\" is not an integer");
    return f.integer;
  }
  double number(const std::string& name) const {  // null: NaN, an empty region's metric
    const json::Value& f = field(name, json::Value::Type::Number);
    return f.type == json::Value::Type::Null ? std::nan("") : f.number;
  }
};

DisparityMetrics metricsFrom(const json::Value& v, const std::string& path) {
  const Reader r{v, path};
  DisparityMetrics m;
  m.pixels = r.integer("pixels");
  m.epe = r.number("epe");
  m.bad05 = r.number("bp0.5");
  m.bad1 = r.number("bp1");
  m.bad2 = r.number("bp2");
  m.bad3 = r.number("bp3");
  m.d1 = r.number("d1");
  return m;
}

// An Error unless the file's run fields are key's.
void requireKey(const Reader& r, const EvalRunKey& key) {
  const bool same = r.string("dataset") == key.dataset && r.string("model") == key.model &&
                    r.string("setup") == key.setup && r.integer("iterations") == key.iterations &&
                    r.integer("scenes_total") == static_cast<int64_t>(key.scenes);
  if (!same)
    throw Error(ErrorKind::InvalidArgument,
                "'" + r.path + "' holds another run's results (" + r.string("model") + ", " + r.string("setup") +
                    ", on " + r.string("dataset") + ", " + std::to_string(r.integer("iterations")) + " iterations, " +
                    std::to_string(r.integer("scenes_total")) + " scenes) than this one's (" + key.model + ", " +
                    key.setup + ", on " + key.dataset + ", " + std::to_string(key.iterations) + " iterations, " +
                    std::to_string(key.scenes) + " scenes): give another results directory");
}

}  // namespace

std::string sceneRecordPath(const std::string& dir, size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.json", index);
  return (fs::path(dir) / "scenes" / name).string();
}

std::string shardSummaryPath(const std::string& dir, int shard, int shards) {
  return (fs::path(dir) / ("shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".json")).string();
}

void writeSceneRecord(const std::string& path, const EvalRunKey& key, const std::string& device, size_t index,
                      const EvalRow& row) {
  fs::create_directories(fs::path(path).parent_path());
  std::string text = "{" + keyJson(key, device) + ",\n \"index\": " + std::to_string(index) +
                     ", \"scene\": " + json::quote(row.scene) + ", \"width\": " + std::to_string(row.width) +
                     ", \"height\": " + std::to_string(row.height) + ", \"inference_ms\": " + exact(row.inferenceMs) +
                     ",\n \"all\": " + metricsJson(row.metrics.all);
  if (row.metrics.nonOccluded) text += ",\n \"noc\": " + metricsJson(*row.metrics.nonOccluded);
  if (row.metrics.occluded) text += ",\n \"occ\": " + metricsJson(*row.metrics.occluded);
  writeTextAtomically(path, text + "}\n");
}

namespace {

// The row of the record v (read from path): scene `index` of key's run and, when `scene` is
// given, named so.
EvalRow rowOf(const json::Value& v, const std::string& path, const EvalRunKey& key, size_t index,
              const std::string* scene) {
  const Reader r{v, path};
  requireKey(r, key);
  if (r.integer("index") != static_cast<int64_t>(index) || (scene && r.string("scene") != *scene))
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' holds scene " + std::to_string(r.integer("index")) + " '" +
                                                r.string("scene") + "', expected scene " + std::to_string(index) +
                                                (scene ? " '" + *scene + "'" : std::string()) +
                                                ": the dataset changed, give another results directory");
  EvalRow row;
  row.scene = r.string("scene");
  row.width = r.integer("width");
  row.height = r.integer("height");
  row.inferenceMs = r.number("inference_ms");
  row.metrics.all = metricsFrom(r.field("all", json::Value::Type::Object), path);
  if (const json::Value* noc = v.find("noc")) row.metrics.nonOccluded = metricsFrom(*noc, path);
  if (const json::Value* occ = v.find("occ")) row.metrics.occluded = metricsFrom(*occ, path);
  return row;
}

}  // namespace

std::optional<EvalRow> readSceneRecord(const std::string& path, const EvalRunKey& key, size_t index,
                                       const std::string& scene) {
  if (!fs::exists(path)) return std::nullopt;
  return rowOf(readJson(path), path, key, index, &scene);
}

void writeShardSummary(const std::string& path, const EvalRunKey& key, const std::string& device, int shard, int shards,
                       size_t computed, size_t reused) {
  fs::create_directories(fs::path(path).parent_path());
  writeTextAtomically(path, "{" + keyJson(key, device) + ",\n \"shard\": " + std::to_string(shard) + ", \"shards\": " +
                                std::to_string(shards) + ", \"computed\": " + std::to_string(computed) +
                                ", \"reused\": " + std::to_string(reused) + "}\n");
}

EvalRun mergeEvalResults(const std::string& dir) {
  if (!fs::is_directory(dir)) throw Error(ErrorKind::Io, "results directory '" + dir + "' does not exist");
  std::vector<std::string> summaries;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("shard-", 0) == 0 && e.path().extension() == ".json") summaries.push_back(e.path().string());
  }
  if (summaries.empty())
    throw Error(ErrorKind::InvalidArgument, "'" + dir +
                                                "' holds no shard summaries (shard-I-of-N.json): no shard "
                                                "has finished");
  std::sort(summaries.begin(), summaries.end());
  // The first summary fixes the run; every other must be of the same run and shard count.
  const json::Value first = readJson(summaries.front());
  const Reader f{first, summaries.front()};
  const EvalRunKey key{f.string("dataset"), f.string("model"), f.string("setup"),
                       static_cast<int>(f.integer("iterations")), static_cast<size_t>(f.integer("scenes_total"))};
  const int64_t shards = f.integer("shards");
  std::set<int64_t> finished;
  std::set<std::string> devices;
  for (const std::string& path : summaries) {
    const json::Value v = readJson(path);
    const Reader r{v, path};
    requireKey(r, key);
    if (r.integer("shards") != shards)
      throw Error(ErrorKind::InvalidArgument, "'" + path + "' is a shard of " + std::to_string(r.integer("shards")) +
                                                  ", '" + summaries.front() + "' one of " + std::to_string(shards) +
                                                  ": one results directory per split");
    finished.insert(r.integer("shard"));
    devices.insert(r.string("device"));
  }
  std::string missing;
  for (int64_t s = 0; s < shards; ++s)
    if (!finished.count(s)) missing += (missing.empty() ? "" : ", ") + std::to_string(s);
  if (!missing.empty())
    throw Error(ErrorKind::InvalidArgument, "'" + dir + "': shard(s) " + missing + " of " + std::to_string(shards) +
                                                " have not finished (no summary): rerun them, then merge");

  EvalRun run{key.dataset, key.model, "", key.iterations, {}};
  for (const std::string& d : devices) run.device += (run.device.empty() ? "" : ", ") + d;
  for (size_t i = 0; i < key.scenes; ++i) {
    const std::string path = sceneRecordPath(dir, i);
    if (!fs::exists(path))
      throw Error(ErrorKind::InvalidArgument, "'" + dir + "': scene " + std::to_string(i) + " has no record ('" + path +
                                                  "') though every shard finished");
    run.rows.push_back(rowOf(readJson(path), path, key, i, nullptr));
  }
  return run;
}

}  // namespace cogstereo
