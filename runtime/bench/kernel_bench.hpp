#pragma once
// Every kernel shape the models run, timed where they run it: each model is built with GPU
// timestamps around every node, run `reps` times, and its nodes are grouped by op, shaders and
// signature (shapes and work-changing attributes, runtime/graph/node_signature.hpp). A group is
// one unique kernel shape; its figures are per call, from each node's median over the runs, with
// its place under the roofline of the device's peaks, measured in the same run.
#include <string>
#include <vector>

#include "bench/network.hpp"
#include "bench/peaks.hpp"
#include "bench/stats.hpp"
#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::bench {

struct KernelBenchOptions {
  std::vector<std::string> models = {"igev"};  // of builtinModels(), seeded weights
  std::string weights;                         // a converted file instead of `models`
  NetworkShape shape;
  int warmup = 1, reps = 3;
  std::string filter;  // keep kernels whose op or shader names contain it; empty: all
  ContextOptions context;
  CompileOptions compile;
};

struct KernelShape {
  std::string op, shaders, signature;  // shaders in dispatch order, joined by '+' ("6x(a+b)" for chunks)
  std::vector<std::string> models;     // the models that run it
  std::string exampleNode;             // the first node that runs it
  int calls = 0;                       // its nodes in one run of every model
  Summary ms;                          // one call: over its nodes' medians
  double totalMs = 0;                  // the sum of its nodes' medians
  double gflop = 0, gbytes = 0;        // one call
};

struct KernelBenchResult {
  std::string device, driver;
  std::vector<std::string> models;
  Peaks peaks;
  std::vector<KernelShape> kernels;  // most total time first
};

// A node's shaders in dispatch order, joined by '+'; a node split into chunks (a binding past
// the device's limits) repeats one pattern, written once with its count: "6x(a+b+c)".
std::string shaderList(const std::vector<std::string>& names);

// Throws cogstereo::Error: an unknown model, a device without timestamp queries.
KernelBenchResult benchKernels(const KernelBenchOptions& options);

}  // namespace cogstereo::bench
