#pragma once
// The whole public API: the runners (weights file in, disparity or depth out), and below them a
// Context (device), HostTensors, a Graph and the Executor that runs it, and the WeightStore that
// reads converted checkpoints.
#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/context.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "cogstereo/runner.hpp"
#include "cogstereo/tensor.hpp"
#include "cogstereo/weights.hpp"
