#pragma once
// The network a benchmark runs: one of the five families, built through its public class as an
// application would, on seeded weights of a built-in configuration when no file is given (speed
// does not depend on the values), fed a fixed pixel pattern.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/raft_stereo.hpp"

namespace cogstereo::bench {

// The built-in configurations a benchmark can seed: dav2-vits, dav2-vitb, dav2-vitl, igev,
// selective-igev, raft-stereo, raft-stereo-realtime, cogstereo-vits, cogstereo-vitb, cogstereo-vitl.
const std::vector<std::string>& builtinModels();

// A directory that is removed with this.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// What the network is built with. Its image size, and for stereo networks the GRU iterations;
// inputSize is DAv2's short side (CogStereo's DAv2 branch too).
struct NetworkShape {
  int64_t height = 480, width = 640;
  int iterations = 32;
  int64_t inputSize = 518;
};

// The weights a benchmark uses: the given file, or seeded ones of `model` written into
// `scratch`; family and model as the file's metadata gives them. Throws cogstereo::Error for an
// unknown model.
struct RunWeights {
  std::string path, family, model;
};
RunWeights runWeights(const std::string& model, const std::string& weightsFile, const TempDir& scratch);

class Network {
 public:
  Network(Context& ctx, const RunWeights& weights, const NetworkShape& shape, const CompileOptions& compile);
  HostTensor run();  // the depth or disparity
  Executor& executor();

 private:
  Image8 left_, right_;
  std::unique_ptr<DepthAnythingV2> dav2_;
  std::unique_ptr<IgevStereo> igev_;
  std::unique_ptr<RaftStereo> raft_;
  std::unique_ptr<CogStereo> cog_;
};

}  // namespace cogstereo::bench
