// RaftStereo: the compiled RAFT-Stereo graph for one image size.
#include "cogstereo/raft_stereo.hpp"

#include "models/stereo_run.hpp"

namespace cogstereo {

RaftStereo::RaftStereo(Context& context, const std::string& weightsPath, int64_t height, int64_t width, int iterations,
                       const CompileOptions& options)
    : height_(height), width_(width), iterations_(iterations) {
  const WeightStore weights(weightsPath);
  cfg_ = RaftStereoConfig::fromWeights(weights);
  const Graph g = buildRaftStereoGraph(weights, cfg_, height, width, {.iterations = iterations});
  exec_ = std::make_unique<Executor>(context, g, options);
}

HostTensor RaftStereo::run(const Image8& left, const Image8& right, const Progress& progress) {
  return models::runStereoGraph(*exec_, left, right, height_, width_, iterations_, progress);
}

}  // namespace cogstereo
