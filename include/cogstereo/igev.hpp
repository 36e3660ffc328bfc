#pragma once
// IGEV-Stereo (CVPR 2023): disparity from a rectified stereo pair, for the public sceneflow.pth
// checkpoint once converted; and Selective-IGEV (Selective-Stereo, CVPR 2024), IGEV with another
// update loop, for its public checkpoint. A model is compiled for one image size and iteration
// count.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/weights.hpp"

namespace cogstereo {

struct IgevConfig {
  std::string name;  // "igev", "igev-tiny", "selective-igev", "selective-igev-tiny"
  // Selective-IGEV: channel and spatial attention on the context instead of context_zqr_convs,
  // Selective Recurrent Units (1x1 and 3x3 GRUs mixed by the attention) instead of ConvGRUs.
  bool selective = false;
  int64_t hiddenDim = 128;  // ConvGRU width, the same at all three levels
  int64_t gruLevels = 3;    // 1/4, 1/8, 1/16 (upstream's and the only one its checkpoint layout fits)
  int64_t corrLevels = 2;   // geometry / correlation pyramid levels
  int64_t corrRadius = 4;   // lookup taps: 2 * radius + 1 per level
  int64_t maxDisp = 192;    // full-resolution pixels; the cost volume holds maxDisp / 4 bins
  // Context encoder widths at full resolution, 1/2 and 1/4 (and below); upstream's are 64, 96, 128.
  std::array<int64_t, 3> contextDims{64, 96, 128};

  int64_t disparities() const { return maxDisp / 4; }
  // Channels of one geometry lookup: per level (2r + 1) taps of the 8 volume groups and of the correlation.
  int64_t geometryChannels() const;

  static IgevConfig fromWeights(const WeightStore& weights);
  // "igev", "igev-tiny" (weights/reference/igev.py), "selective-igev", "selective-igev-tiny"
  // (weights/reference/selective_igev.py).
  static IgevConfig builtin(const std::string& name);
  std::string toJson() const;  // the metadata "config" entry
  // Every tensor a converted file holds, with its shape, including the training-only upsampler
  // (spx, spx_2, spx_4) and the BatchNorms upstream registers but never runs.
  std::vector<ExpectedWeight> expectedWeights() const;
};

// The smallest image side the network takes: five stride-2 stages (1/32).
inline constexpr int64_t kIgevMinSide = 32;

struct IgevGraphOptions {
  int iterations = 32;
  // Also output every stage the goldens hold: features, volumes, the initial disparity,
  // each iteration's disparity ("disp_iter_<k>", 1/4 resolution), the context, ...
  bool stages = false;
};

// Inputs "left" and "right" {1, 3, H, W}, already normalised to 2 * (x / 255) - 1 (any H, W of
// at least 32: the graph replicate-pads to multiples of 32 and crops back). Output "disparity"
// {1, 1, H, W} in full-resolution pixels. A mark after every iteration ("iteration <k>").
// Selective-IGEV's stages have per level "context.<l>.0" (the attended context) and
// "context.<l>.1" (its spatial attention) where IGEV's have "context.<l>".
Graph buildIgevGraph(const WeightStore& weights, const IgevConfig& cfg, int64_t height, int64_t width,
                     const IgevGraphOptions& options = {});

class IgevStereo {
 public:
  IgevStereo(Context& context, const std::string& weightsPath, int64_t height, int64_t width, int iterations = 32,
             const CompileOptions& options = {});
  // Called after each GRU iteration with (iterations done, total).
  using Progress = std::function<void(int done, int total)>;
  // Disparity of the left image, {1, 1, H, W}; both images must have the size the model was built for.
  HostTensor run(const Image8& left, const Image8& right, const Progress& progress = {});
  const IgevConfig& config() const { return cfg_; }
  Executor& executor() { return *exec_; }

 private:
  IgevConfig cfg_;
  int64_t height_, width_;
  int iterations_;
  std::unique_ptr<Executor> exec_;
};

// An Error naming both sizes unless the two images have one size.
void checkStereoPair(const Image8& left, const Image8& right);

// IGEV's input normalisation, in upstream's fp32 op order: 2 * (x / 255) - 1, as RGB planes
// {1, 3, H, W}; the second form takes RGB planes of values 0..255.
HostTensor igevNormalize(const Image8& image);
HostTensor igevNormalize(HostTensor rgb255);

}  // namespace cogstereo
