// RAFT-Stereo's configuration: read from a converted file's metadata, the built-in ones, and
// the key list, derived from the graph builder.
#include "cogstereo/error.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "models/config_fields.hpp"
#include "models/model_configs.hpp"
#include "models/raft_stereo_graph.hpp"
#include "weights/json.hpp"

namespace cogstereo {

// The configurations of weights/reference/raft_stereo.py's CONFIGS.
RaftStereoConfig RaftStereoConfig::builtin(const std::string& name) {
  RaftStereoConfig c;
  c.name = name;
  const bool tiny = name == "raft-stereo-tiny" || name == "raft-stereo-realtime-tiny";
  const bool realtime = name == "raft-stereo-realtime" || name == "raft-stereo-realtime-tiny";
  if (!tiny && !realtime && name != "raft-stereo")
    throw Error(ErrorKind::InvalidArgument, "unknown RAFT-Stereo model '" + name +
                                                "'; known: raft-stereo, raft-stereo-realtime, raft-stereo-tiny, "
                                                "raft-stereo-realtime-tiny");
  if (tiny) {
    c.hiddenDim = 32;
    c.corrLevels = 2;
    c.corrRadius = 2;
  }
  if (realtime) {  // upstream's --shared_backbone --n_downsample 3 --n_gru_layers 2 --slow_fast_gru
    c.gruLevels = 2;
    c.downsample = 3;
    c.sharedBackbone = true;
    c.slowFast = true;
  }
  return c;
}

RaftStereoConfig RaftStereoConfig::fromWeights(const WeightStore& weights) {
  const std::string& p = weights.path();
  const std::string& model = weights.metadataValue("model");
  if (weights.metadataValue("family") != "raft-stereo")
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + p + "' hold model '" + model + "', expected a RAFT-Stereo model (raft-stereo, ...)");
  return models::raftStereoConfigFromJson(json::parse(weights.metadataValue("config")), model, p);
}

namespace models {

RaftStereoConfig raftStereoConfigFromJson(const json::Value& c, const std::string& model, const std::string& p) {
  RaftStereoConfig cfg;
  cfg.name = model;
  const std::vector<int64_t> hidden = models::intList(c, "hidden_dims", p);
  cfg.gruLevels = models::intField(c, "n_gru_layers", p);
  cfg.downsample = models::intField(c, "n_downsample", p);
  cfg.corrLevels = models::intField(c, "corr_levels", p);
  cfg.corrRadius = models::intField(c, "corr_radius", p);
  cfg.sharedBackbone = models::boolField(c, "shared_backbone", p);
  cfg.slowFast = models::boolField(c, "slow_fast_gru", p);
  const std::string& norm = models::stringField(c, "context_norm", p);
  // The limits of weights/reference/raft_stereo.py, and of the runtime: a batch-norm context net
  // (every public checkpoint's), hidden widths in whole texels, at most 4 correlation levels.
  if (hidden.size() != 3 || hidden[0] != hidden[1] || hidden[1] != hidden[2] || hidden[0] % 4 || hidden[0] < 4 ||
      cfg.gruLevels < 1 || cfg.gruLevels > 3 || (cfg.downsample != 2 && cfg.downsample != 3) || cfg.corrLevels < 1 ||
      cfg.corrLevels > Graph::kGeometryMaxLevels || cfg.corrRadius < 0 || norm != "batch")
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + p + "': the RAFT-Stereo config of '" + model +
                    "' is outside what the runtime supports (3 equal hidden dims, a multiple of 4; 1 to 3 GRU "
                    "levels; n_downsample 2 or 3; 1 to 4 correlation levels; context_norm batch)");
  cfg.hiddenDim = hidden[0];
  return cfg;
}

}  // namespace models

std::string RaftStereoConfig::toJson() const {
  const std::string h = std::to_string(hiddenDim);
  auto flag = [](bool b) { return b ? "true" : "false"; };
  return "{\"context_norm\": \"batch\", \"corr_levels\": " + std::to_string(corrLevels) +
         ", \"corr_radius\": " + std::to_string(corrRadius) + ", \"hidden_dims\": [" + h + ", " + h + ", " + h +
         "], \"n_downsample\": " + std::to_string(downsample) + ", \"n_gru_layers\": " + std::to_string(gruLevels) +
         ", \"shared_backbone\": " + flag(sharedBackbone) + ", \"slow_fast_gru\": " + flag(slowFast) + "}";
}

std::vector<ExpectedWeight> RaftStereoConfig::expectedWeights() const { return models::raftStereoKeys(*this); }

}  // namespace cogstereo
