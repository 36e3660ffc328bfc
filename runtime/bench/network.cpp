#include "bench/network.hpp"

#include <unistd.h>

#include "cogstereo/error.hpp"
#include "cogstereo/weights.hpp"

namespace cogstereo::bench {

namespace fs = std::filesystem;

const std::vector<std::string>& builtinModels() {
  static const std::vector<std::string> models = {"dav2-vits",
                                                  "dav2-vitb",
                                                  "dav2-vitl",
                                                  "igev",
                                                  "selective-igev",
                                                  "raft-stereo",
                                                  "raft-stereo-realtime",
                                                  "cogstereo-vits",
                                                  "cogstereo-vitb",
                                                  "cogstereo-vitl"};
  return models;
}

TempDir::TempDir(const std::string& name)
    : path(fs::temp_directory_path() / ("cogstereo_bench_" + name + "_" + std::to_string(::getpid()))) {
  fs::remove_all(path);
  fs::create_directories(path);
}
TempDir::~TempDir() { fs::remove_all(path); }

namespace {

std::string familyOf(const std::string& model) {
  for (const char* family : {"raft-stereo", "selective-igev"})
    if (model.rfind(family, 0) == 0) return family;
  return model.substr(0, model.find('-'));
}

// Seeded weights for a built-in configuration, written to `path`.
void writeSeeded(const std::string& model, const std::string& path) {
  const std::string family = familyOf(model);
  if (family == "dav2") {
    const Dav2Config cfg = Dav2Config::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "dav2"}, {"model", model}, {"config", cfg.toJson()}});
  } else if (family == "igev" || family == "selective-igev") {
    const IgevConfig cfg = IgevConfig::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", family}, {"model", model}, {"config", cfg.toJson()}});
  } else if (family == "raft-stereo") {
    const RaftStereoConfig cfg = RaftStereoConfig::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "raft-stereo"}, {"model", model}, {"config", cfg.toJson()}});
  } else if (family == "cogstereo") {
    const CogStereoConfig cfg = CogStereoConfig::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "cogstereo"}, {"model", cfg.name}, {"config", cfg.toJson()}});
  } else {
    std::string names;
    for (const std::string& m : builtinModels()) names += (names.empty() ? "" : ", ") + m;
    throw Error(ErrorKind::InvalidArgument, "model '" + model + "' is not one of " + names);
  }
}

Image8 pattern(int64_t h, int64_t w, uint32_t salt) {
  Image8 img{static_cast<int>(h), static_cast<int>(w), std::vector<unsigned char>(static_cast<size_t>(h * w * 3))};
  for (size_t i = 0; i < img.bgr.size(); ++i) img.bgr[i] = static_cast<unsigned char>(((i + salt) * 2654435761u) >> 24);
  return img;
}

}  // namespace

RunWeights runWeights(const std::string& model, const std::string& weightsFile, const TempDir& scratch) {
  RunWeights w{weightsFile, "", model};
  if (w.path.empty()) {
    w.path = (scratch.path / (model + ".safetensors")).string();
    writeSeeded(model, w.path);
  }
  const WeightStore store(w.path);
  w.family = store.metadataValue("family");
  if (w.family != "dav2" && w.family != "igev" && w.family != "selective-igev" && w.family != "raft-stereo" &&
      w.family != "cogstereo")
    throw Error(ErrorKind::InvalidArgument,
                "'" + w.path + "' holds a " + w.family +
                    " network; the benchmarks run dav2, igev, selective-igev, raft-stereo and cogstereo");
  if (store.metadata().count("model")) w.model = store.metadataValue("model");
  return w;
}

Network::Network(Context& ctx, const RunWeights& w, const NetworkShape& s, const CompileOptions& compile)
    : left_(pattern(s.height, s.width, 0)), right_(pattern(s.height, s.width, 7)) {
  if (w.family == "dav2")
    dav2_ = std::make_unique<DepthAnythingV2>(ctx, w.path, s.height, s.width, s.inputSize, compile);
  else if (w.family == "igev" || w.family == "selective-igev")
    igev_ = std::make_unique<IgevStereo>(ctx, w.path, s.height, s.width, s.iterations, compile);
  else if (w.family == "raft-stereo")
    raft_ = std::make_unique<RaftStereo>(ctx, w.path, s.height, s.width, s.iterations, compile);
  else
    cog_ = std::make_unique<CogStereo>(ctx, w.path, s.height, s.width, s.iterations, s.inputSize, compile);
}

HostTensor Network::run() {
  if (dav2_) return dav2_->run(left_);
  if (igev_) return igev_->run(left_, right_);
  if (raft_) return raft_->run(left_, right_);
  return cog_->run(left_, right_).disparity;
}

Executor& Network::executor() {
  if (dav2_) return dav2_->executor();
  if (igev_) return igev_->executor();
  if (raft_) return raft_->executor();
  return cog_->executor();
}

}  // namespace cogstereo::bench
