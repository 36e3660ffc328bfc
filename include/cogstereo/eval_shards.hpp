#pragma once
// A results directory for evaluation split over processes (cogstereo eval --shard I/N
// --results DIR, then --merge DIR; docs/cluster.md): one record per scene, at full precision,
// so that the merged table, CSV and JSON are a single run's bit for bit; and one summary per
// finished shard, so that the merge knows every shard ran to its end.
//   DIR/scenes/<index>.json    a scene's metrics and time (index: its place in the sorted list)
//   DIR/shard-<I>-of-<N>.json  shard I's summary, written last
#include <optional>
#include <string>

#include "cogstereo/eval.hpp"

namespace cogstereo {

// What every record and summary of one evaluation shares: a record of another run is an Error,
// never mixed into this one.
struct EvalRunKey {
  std::string dataset, model;
  // What else decides the disparities: the weights file's name and size and the precision, or
  // SGBM's settings (a retrained file of the same model is another run).
  std::string setup;
  int iterations = 0;
  size_t scenes = 0;  // in the whole list, before sharding
};

std::string sceneRecordPath(const std::string& dir, size_t index);
// Also where a `cogstereo stereo` shard leaves its summary when --results is not given.
std::string shardSummaryPath(const std::string& dir, int shard, int shards);

void writeSceneRecord(const std::string& path, const EvalRunKey& key, const std::string& device, size_t index,
                      const EvalRow& row);
// The scene's row when `path` holds it (empty when there is no file); an Error naming the file
// when it holds another run's scene or is not a record.
std::optional<EvalRow> readSceneRecord(const std::string& path, const EvalRunKey& key, size_t index,
                                       const std::string& scene);

void writeShardSummary(const std::string& path, const EvalRunKey& key, const std::string& device, int shard, int shards,
                       size_t computed, size_t reused);

// Every shard's summary and every scene's record under dir, as the one run they make: rows in
// the list's order, the device the shards name (joined when they differ). An Error names the
// shards that have not finished, the scenes without a record, and summaries of different runs.
EvalRun mergeEvalResults(const std::string& dir);

}  // namespace cogstereo
