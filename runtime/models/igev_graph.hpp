#pragma once
// The IGEV graph builder behind buildIgevGraph, over any WeightReader: IgevConfig uses it
// with a KeyRecorder to list the checkpoint keys the model reads, CogStereo with its hooks.
#include "cogstereo/igev.hpp"
#include "models/weight_reader.hpp"

namespace cogstereo::models {

// Where a model built on IGEV changes it (weights/reference/igev.py has the same hook points).
class IgevHooks {
 public:
  virtual ~IgevHooks() = default;
  // The classifier's logits {1, 1, D, h, w} at 1/4, before the initial disparity regression.
  virtual void onCost(TensorRef /*logits*/) {}
  // The 1/4-level GRU context (cz, cr, cq as channels [0, 3 hidden)): the context to use.
  virtual TensorRef onContext04(TensorRef context) { return context; }
  // Iteration k's new disparity (disp + delta) and the one it started from: the disparity the
  // next iteration starts from.
  virtual TensorRef onIteration(int /*k*/, TensorRef dispNew, TensorRef /*dispPrev*/) { return dispNew; }
};

// The padded 1/4-resolution size and the crop back, for hooks that add outputs.
struct IgevFrame {
  int64_t height = 0, width = 0;  // the input
  int top = 0, left = 0;          // where the input sits in the padded image
  TensorRef spxLogits;            // context_upsample's weights at full (padded) resolution
};

IgevFrame buildIgev(Graph& g, WeightReader& weights, const IgevConfig& cfg, int64_t height, int64_t width,
                    const IgevGraphOptions& options, IgevHooks* hooks = nullptr);

}  // namespace cogstereo::models
