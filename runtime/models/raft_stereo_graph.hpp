#pragma once
// The RAFT-Stereo graph builder behind buildRaftStereoGraph, over any WeightReader:
// raftStereoKeys runs it with a KeyRecorder to list the checkpoint keys the model reads,
// CogStereo with its hooks.
#include "cogstereo/raft_stereo.hpp"
#include "models/stereo_hooks.hpp"
#include "models/weight_reader.hpp"

namespace cogstereo::models {

// Every key a checkpoint of the configuration holds (RaftStereoConfig::expectedWeights).
std::vector<ExpectedWeight> raftStereoKeys(const RaftStereoConfig& cfg);

StereoFrame buildRaftStereo(Graph& g, WeightReader& weights, const RaftStereoConfig& cfg, int64_t height, int64_t width,
                            const IgevGraphOptions& options, StereoHooks* hooks = nullptr);

}  // namespace cogstereo::models
