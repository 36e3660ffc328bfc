#pragma once
// Where a model built on a stereo network changes it (CogStereo's modules, on IGEV-Stereo,
// Selective-IGEV or RAFT-Stereo): weights/reference/igev.py, selective_igev.py and
// raft_stereo.py have the same hook points. Each default leaves the network as it is.
#include "cogstereo/graph.hpp"
#include "models/stereo_input.hpp"

namespace cogstereo::models {

class StereoHooks {
 public:
  virtual ~StereoHooks() = default;
  // The network's cost volume, once: IGEV's classifier logits {1, 1, D, h, w} before the initial
  // disparity regression, or RAFT-Stereo's first correlation lookup {1, levels * (2r + 1), h, w}
  // (at disparity 0), before the context.
  virtual void onCost(TensorRef /*cost*/) {}
  // The finest GRU level's context as IGEV and RAFT-Stereo have it, cz, cr, cq as channels
  // [0, 3 hidden): the context to use.
  virtual TensorRef onFinestContext(TensorRef context) { return context; }
  // Selective-IGEV's finest context features, before its channel and spatial attention: the
  // features to use.
  virtual TensorRef onFinestContextInput(TensorRef inp) { return inp; }
  // Iteration k's new disparity (disp + delta) and the one it started from, at the GRU
  // resolution: the disparity the next iteration starts from.
  virtual TensorRef onIteration(int /*k*/, TensorRef dispNew, TensorRef /*dispPrev*/) { return dispNew; }
};

// How the network brought its disparity to the output, for hooks that add outputs.
struct StereoFrame {
  StereoInput input;          // the padding, and the crop back
  TensorRef upsampleWeights;  // IGEV: context_upsample's logits at the padded full resolution;
                              // RAFT-Stereo: the convex mask's logits at the GRU resolution
  int convexFactor = 0;       // RAFT-Stereo's convex upsampling factor; 0: IGEV's context upsampling
};

}  // namespace cogstereo::models
