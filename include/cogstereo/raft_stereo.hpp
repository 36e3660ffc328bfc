#pragma once
// RAFT-Stereo (3DV 2021): disparity from a rectified stereo pair, for the public checkpoints once
// converted (raftstereo-sceneflow, -middlebury and -eth3d as "raft-stereo", raftstereo-realtime as
// "raft-stereo-realtime"). A model is compiled for one image size and iteration count.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/weights.hpp"

namespace cogstereo {

struct RaftStereoConfig {
  std::string name;             // "raft-stereo", "raft-stereo-realtime", "raft-stereo-tiny", ...
  int64_t hiddenDim = 128;      // ConvGRU width, the same at every level
  int64_t gruLevels = 3;        // 1 to 3: the finest at 1/2^downsample, each next one half of it
  int64_t downsample = 2;       // the disparity field at 1/2^downsample: 2 or 3
  int64_t corrLevels = 4;       // correlation pyramid levels
  int64_t corrRadius = 4;       // lookup taps: 2 * radius + 1 per level
  bool sharedBackbone = false;  // the context net's trunk also gives the matching features
  bool slowFast = false;        // the coarser GRUs run again before each full update

  int64_t factor() const { return int64_t{1} << downsample; }
  int64_t correlationChannels() const { return corrLevels * (2 * corrRadius + 1); }

  static RaftStereoConfig fromWeights(const WeightStore& weights);
  // The configurations of weights/reference/raft_stereo.py.
  static RaftStereoConfig builtin(const std::string& name);
  std::string toJson() const;  // the metadata "config" entry, as weights/convert.py writes it
  // Every tensor a converted file holds, with its shape, including the heads of GRU levels the
  // configuration does not run and the norm upstream registers twice.
  std::vector<ExpectedWeight> expectedWeights() const;
};

// The smallest image side: the context net's coarsest level is 1/2^(downsample + gruLevels - 1),
// and the input is padded to multiples of 32 anyway.
inline constexpr int64_t kRaftStereoMinSide = 32;

// Inputs "left" and "right" {1, 3, H, W}, normalised as IGEV's (igevNormalize: upstream's is the
// same); any H, W of at least 32, replicate-padded to multiples of 32 and cropped back. Output
// "disparity" {1, 1, H, W} in full-resolution pixels (the negated x flow). A mark after every
// iteration ("iteration <k>"). Stages (options.stages): fmap_left/right, net.l, inp.l,
// context.l, all_pairs_corr, corr_0, disp_iter_k (low resolution), up_mask, disp_up.
Graph buildRaftStereoGraph(const WeightStore& weights, const RaftStereoConfig& cfg, int64_t height, int64_t width,
                           const IgevGraphOptions& options = {});

class RaftStereo {
 public:
  RaftStereo(Context& context, const std::string& weightsPath, int64_t height, int64_t width, int iterations = 32,
             const CompileOptions& options = {});
  using Progress = std::function<void(int done, int total)>;
  // Disparity of the left image, {1, 1, H, W}; both images must have the size the model was built for.
  HostTensor run(const Image8& left, const Image8& right, const Progress& progress = {});
  const RaftStereoConfig& config() const { return cfg_; }
  Executor& executor() { return *exec_; }

 private:
  RaftStereoConfig cfg_;
  int64_t height_, width_;
  int iterations_;
  std::unique_ptr<Executor> exec_;
};

}  // namespace cogstereo
