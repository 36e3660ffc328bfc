#pragma once
// The IGEV graph builder behind buildIgevGraph, over any WeightReader: IgevConfig uses it
// with a KeyRecorder to list the checkpoint keys the model reads.
#include "cogstereo/igev.hpp"
#include "models/weight_reader.hpp"

namespace cogstereo::models {

void buildIgev(Graph& g, WeightReader& weights, const IgevConfig& cfg, int64_t height, int64_t width,
               const IgevGraphOptions& options);

}  // namespace cogstereo::models
