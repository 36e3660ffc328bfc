#pragma once
// The Depth-Anything-V2 builder behind buildDav2Graph, into any graph, for the models that tap
// DAv2's features (CogStereo).
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/dav2.hpp"

namespace cogstereo::models {

// How far to build: the ViT's tapped token maps only, also the DPT fusion paths, or the depth.
enum class Dav2Extent { Tokens, Paths, Depth };

struct Dav2Parts {
  std::vector<TensorRef> tokens;   // each tapped block's tokens {1, C, gh, gw}, in Dav2Config::tappedBlocks order
  std::vector<TensorRef> paths;    // DPT fusion outputs path_4, path_3, path_2, path_1 (Paths and Depth)
  std::optional<TensorRef> depth;  // {1, 1, 14 gh, 14 gw} (Depth)
};

// image: {1, 3, netH, netW}, preprocessed, sides multiples of the patch size. prefix is put
// before every checkpoint key and node name ("dav2." inside a CogStereo file).
Dav2Parts buildDav2(Graph& g, const WeightStore& weights, const std::string& prefix, const Dav2Config& cfg,
                    TensorRef image, Dav2Extent extent);

}  // namespace cogstereo::models
