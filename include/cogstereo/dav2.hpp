#pragma once
// Depth-Anything-V2 (DINOv2 ViT-S/B/L + DPT head): relative inverse depth from one image.
// A model is compiled for one image size; build another for another size.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/weights.hpp"

namespace cogstereo {

struct Dav2Config {
  std::string name;  // "dav2-vits", ...
  int64_t embedDim = 0, depth = 0, heads = 0, mlpRatio = 4;
  std::vector<int64_t> tappedBlocks;  // 4 block indices whose outputs feed the DPT head
  int64_t features = 0;               // DPT fusion width
  std::vector<int64_t> outChannels;   // DPT reassemble widths
  int64_t patchSize = 14, pretrainedGrid = 37;

  // From a converted file's metadata; an Error names the file when it holds another model.
  static Dav2Config fromWeights(const WeightStore& weights);
  // The public configurations "dav2-vits", "dav2-vitb", "dav2-vitl", and "dav2-tiny" for tests.
  static Dav2Config builtin(const std::string& name);
  // The metadata "config" entry weights/convert.py writes for this config.
  std::string toJson() const;
  // Every tensor a converted file of this config holds, with its shape.
  std::vector<ExpectedWeight> expectedWeights() const;
};

// The graph for a network input of netH x netW (multiples of 14) whose depth is resized to
// outH x outW. Input "image" {1, 3, netH, netW} (preprocessed); outputs "depth" {1, 1, outH, outW}
// and, with stages = true, "tokens_<block>" (each tap, {1, C, h, w}), "dpt_path_<n>" and
// "depth_network" (at 14 x the patch grid), for tests and for CogStereo, which taps them.
Graph buildDav2Graph(const WeightStore& weights, const Dav2Config& cfg, int64_t netH, int64_t netW, int64_t outH,
                     int64_t outW, bool stages);

class DepthAnythingV2 {
 public:
  // inputSize: the short side the image is resized to (a multiple of 14; upstream: 518).
  DepthAnythingV2(Context& context, const std::string& weightsPath, int64_t imageH, int64_t imageW,
                  int64_t inputSize = 518, const CompileOptions& options = {});
  // Relative inverse depth at the image size, {1, 1, H, W}; the image must have the size the
  // model was built for.
  HostTensor run(const Image8& image);
  const Dav2Config& config() const { return cfg_; }
  Executor& executor() { return *exec_; }

 private:
  Dav2Config cfg_;
  int64_t imageH_, imageW_, inputSize_;
  std::unique_ptr<Executor> exec_;
};

}  // namespace cogstereo
