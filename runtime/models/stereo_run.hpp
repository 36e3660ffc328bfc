#pragma once
// One pair through a compiled stereo graph (inputs "left" and "right", output "disparity", a
// mark "iteration <k>" after each iteration): the checks and progress IgevStereo and RaftStereo share.
#include <functional>

#include "cogstereo/executor.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::models {

HostTensor runStereoGraph(Executor& exec, const Image8& left, const Image8& right, int64_t height, int64_t width,
                          int iterations, const std::function<void(int done, int total)>& progress);

}  // namespace cogstereo::models
