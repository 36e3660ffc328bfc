#include "cli/batch_results.hpp"

#include <cstdio>

#include "cogstereo/io.hpp"
#include "weights/json.hpp"

namespace cogstereo::cli {

void writeBatchResults(const std::string& path, const std::string& model, const std::string& device, Shard shard,
                       size_t total, const std::vector<PairDone>& done) {
  std::string text = "{\"model\": " + json::quote(model) + ", \"device\": " + json::quote(device) +
                     ", \"shard\": " + std::to_string(shard.index) + ", \"shards\": " + std::to_string(shard.count) +
                     ", \"pairs_total\": " + std::to_string(total) + ",\n \"pairs\": [";
  for (size_t i = 0; i < done.size(); ++i) {
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.3f", done[i].inferenceMs);
    text += std::string(i ? "," : "") + "\n  {\"index\": " + std::to_string(done[i].index) +
            ", \"name\": " + json::quote(done[i].name) + ", \"ran\": " + (done[i].ran ? "true" : "false") +
            ", \"inference_ms\": " + (done[i].ran ? std::string(ms) : "null") + "}";
  }
  writeTextAtomically(path, text + "\n ]}\n");
}

}  // namespace cogstereo::cli
