#pragma once
// The IGEV graph builder behind buildIgevGraph, over any WeightReader: IgevConfig uses it
// with a KeyRecorder to list the checkpoint keys the model reads, CogStereo with its hooks.
#include "cogstereo/igev.hpp"
#include "models/stereo_hooks.hpp"
#include "models/weight_reader.hpp"

namespace cogstereo::models {

StereoFrame buildIgev(Graph& g, WeightReader& weights, const IgevConfig& cfg, int64_t height, int64_t width,
                      const IgevGraphOptions& options, StereoHooks* hooks = nullptr);

}  // namespace cogstereo::models
