// IGEV-Stereo's configuration: read from a converted file's metadata, the built-in ones, and
// the key list, derived by running the graph builder over a KeyRecorder.
#include <algorithm>

#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "models/config_fields.hpp"
#include "models/model_configs.hpp"
#include "models/igev_graph.hpp"

namespace cogstereo {

int64_t IgevConfig::geometryChannels() const { return corrLevels * (2 * corrRadius + 1) * (8 + 1); }

IgevConfig IgevConfig::fromWeights(const WeightStore& weights) {
  const std::string& family = weights.metadataValue("family");
  const std::string& model = weights.metadataValue("model");
  if (family != "igev" && family != "selective-igev")
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + weights.path() + "' hold model '" + model +
                    "', expected an IGEV-Stereo model (igev, igev-tiny, selective-igev, selective-igev-tiny)");
  return models::igevConfigFromJson(json::parse(weights.metadataValue("config")), model, weights.path(),
                                    family == "selective-igev");
}

namespace models {

IgevConfig igevConfigFromJson(const json::Value& c, const std::string& name, const std::string& p, bool selective) {
  IgevConfig cfg;
  cfg.name = name;
  cfg.selective = selective;
  const std::vector<int64_t> hidden = models::intList(c, "hidden_dims", p);
  cfg.gruLevels = models::intField(c, "n_gru_layers", p);
  cfg.corrLevels = models::intField(c, "corr_levels", p);
  cfg.corrRadius = models::intField(c, "corr_radius", p);
  cfg.maxDisp = models::intField(c, "max_disp", p);
  const int64_t downsample = models::intField(c, "n_downsample", p);
  // Files converted before context_dims existed hold upstream's widths.
  const std::vector<int64_t> context =
      c.find("context_dims") ? models::intList(c, "context_dims", p) : std::vector<int64_t>{64, 96, 128};
  // The limits of weights/reference/igev.py's IGEVConfig, which wrote the file.
  if (hidden.size() != 3 || hidden[0] != hidden[1] || hidden[1] != hidden[2] || hidden[0] % 4 || hidden[0] < 4 ||
      downsample != 2 || cfg.gruLevels != 3 || cfg.corrLevels < 1 || cfg.corrRadius < 0 || cfg.maxDisp < 32 ||
      cfg.maxDisp % 32 || context.size() != 3 || *std::min_element(context.begin(), context.end()) < 1)
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + p + "': the IGEV config of '" + name + "'" +
                    " is outside what the runtime supports (3 equal hidden dims, a multiple "
                    "of 4; n_downsample 2; 3 GRU levels; max_disp a multiple of 32; 3 "
                    "positive context_dims)");
  cfg.hiddenDim = hidden[0];
  std::copy(context.begin(), context.end(), cfg.contextDims.begin());
  // The channel attention's bottleneck is a sixteenth of the GRU width.
  if (selective && cfg.hiddenDim < 16)
    throw Error(ErrorKind::InvalidArgument, "weights '" + p + "': Selective-IGEV '" + name + "' has hidden dims " +
                                                std::to_string(cfg.hiddenDim) +
                                                "; its channel attention needs at least 16");
  return cfg;
}

}  // namespace models

IgevConfig IgevConfig::builtin(const std::string& name) {
  IgevConfig c;
  c.name = name;
  c.selective = name.rfind("selective-", 0) == 0;
  const std::string base = c.selective ? name.substr(10) : name;  // Selective-IGEV's are IGEV's configs
  if (base == "igev") return c;
  if (base == "igev-tiny") {
    c.hiddenDim = 32;
    c.corrRadius = 2;
    c.maxDisp = 64;
    return c;
  }
  throw Error(ErrorKind::InvalidArgument,
              "unknown IGEV model '" + name + "'; known: igev, igev-tiny, selective-igev, selective-igev-tiny");
}

std::string IgevConfig::toJson() const {
  const std::string h = std::to_string(hiddenDim);
  return "{\"context_dims\": [" + std::to_string(contextDims[0]) + ", " + std::to_string(contextDims[1]) + ", " +
         std::to_string(contextDims[2]) + "], \"corr_levels\": " + std::to_string(corrLevels) +
         ", \"corr_radius\": " + std::to_string(corrRadius) + ", \"hidden_dims\": [" + h + ", " + h + ", " + h +
         "], \"max_disp\": " + std::to_string(maxDisp) +
         ", \"n_downsample\": 2, \"n_gru_layers\": " + std::to_string(gruLevels) + "}";
}

std::vector<ExpectedWeight> IgevConfig::expectedWeights() const {
  models::KeyRecorder recorder;
  Graph g;
  models::buildIgev(g, recorder, *this, kIgevMinSide, kIgevMinSide, {.iterations = 1});
  std::vector<ExpectedWeight> keys = recorder.keys();
  auto batchNorm = [&](const std::string& bn, int64_t c) {
    for (const char* field : {".weight", ".bias", ".running_mean", ".running_var"}) keys.push_back({bn + field, {c}});
  };
  // In the checkpoint, never run at inference: upstream registers the downsample BatchNorm a
  // second time as norm3, builds conv1_up's BatchNorm without using it, and keeps the
  // training-only upsampler of the initial disparity (spx, spx_2, spx_4).
  const int64_t c2 = contextDims[1], c3 = contextDims[2];
  const std::pair<const char*, int64_t> norm3[] = {{"layer2", c2}, {"layer3", c3}, {"layer4", c3}, {"layer5", c3}};
  for (const auto& [layer, c] : norm3) batchNorm(std::string("cnet.") + layer + ".0.norm3", c);
  batchNorm("cost_agg.conv1_up.bn", 8);
  keys.push_back({"spx.0.weight", {64, 9, 4, 4}});
  keys.push_back({"spx.0.bias", {9}});
  keys.push_back({"spx_2.conv1.conv.weight", {24, 32, 4, 4}});
  keys.push_back({"spx_2.conv2.conv.weight", {64, 64, 3, 3}});
  keys.push_back({"spx_4.0.conv.weight", {24, 96, 3, 3}});
  keys.push_back({"spx_4.1.weight", {24, 24, 3, 3}});
  return keys;
}

}  // namespace cogstereo
