// compile(): plan kernels and memory, upload constants, build pipelines and descriptor sets,
// warm up, record one command buffer. run(): copy in, submit once, copy out.
#include "cogstereo/executor.hpp"

#include <algorithm>
#include <set>

#include "cogstereo/error.hpp"
#include "graph/binding_limits.hpp"
#include "graph/constant_pool.hpp"
#include "graph/device_memory.hpp"
#include "graph/step_builder.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"
#include "vk/allocator.hpp"
#include "vk/check.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"
#include "vk/pipeline.hpp"
#include "vk/recorder.hpp"

namespace cogstereo {

using graph::IoSlot;
using graph::Step;

// Members that own Vulkan objects are declared in dependency order (vk/handles.hpp), so they
// are destroyed in the reverse: command buffers, pools, views, then memory.
struct Executor::Impl {
  Context::Impl& ctx;
  std::vector<Graph::Node> nodes;
  std::vector<double> nodeFlops;
  bool profile = false;
  bool poison = false;

  graph::ConstantPool constants;
  graph::DeviceMemory memory;

  graph::StepList steps;
  vk::QueryPool queries;
  vk::CommandPool commandPool;  // per executor: executors may record on different threads
  // One command buffer per segment between the graph's marks (one when it has none).
  vk::CommandBuffers cmds;
  std::vector<size_t> segmentEnd;  // node count at the end of each segment
  std::vector<std::string> segmentLabel;
  std::vector<NodeTiming> timings;

  explicit Impl(Context::Impl& c) : ctx(c) {}

  void compile(const Graph& graph, const CompileOptions& options);
  void warmUp();
  void record();
  std::map<std::string, HostTensor> run(const std::map<std::string, HostTensor>& given, const ProgressFn& progress);
};

void Executor::Impl::compile(const Graph& graph, const CompileOptions& options) {
  nodes = graph.nodes();
  commandPool = vk::createCommandPool(ctx.device, ctx.queueFamily);
  profile = options.profile && ctx.info.timestamps;
  poison = options.poisonMemory;
  graph::IoSlots io = graph::findIoSlots(graph);

  // 1. Kernels for every node, with their prepared constants.
  ops::PlanOptions popt;
  popt.device = &ctx.info;
  popt.useSharedMemory = options.useSharedMemory.value_or(ctx.info.preferSharedMemory());
  popt.subgroupGemm = options.subgroupGemm;
  popt.winograd = options.winograd;
  popt.maxScratchBytes = options.maxArenaBytes;
  std::vector<ops::NodeKernels> kernels;
  for (size_t i = 0; i < nodes.size(); ++i) {
    kernels.push_back(ops::planNode(graph, static_cast<int>(i), popt));
    nodeFlops.push_back(kernels.back().flops);
    constants.add(graph, static_cast<int>(i), kernels.back());
  }
  // 2. Binding limits, checked before anything large is allocated.
  graph::checkBindingLimits(graph, kernels, constants, ctx.info);
  // 3. Constants, in one range.
  constants.allocate(*ctx.allocator);

  // 4. Memory: activations by lifetime, then staging for inputs and outputs.
  memory = graph::allocateDeviceMemory(ctx, graph, kernels, std::move(io), options.maxArenaBytes);
  constants.upload(ctx, commandPool.get());

  // 5. Steps: pipelines and descriptor sets.
  steps = graph::buildSteps(ctx, graph, kernels, constants, memory);

  for (const Graph::Mark& m : graph.marks()) {
    segmentEnd.push_back(m.nodeCount);
    segmentLabel.push_back(m.label);
  }
  if (segmentEnd.empty() || segmentEnd.back() != nodes.size()) {
    segmentEnd.push_back(nodes.size());
    segmentLabel.push_back("");
  }
  cmds = vk::CommandBuffers(ctx.device, commandPool.get(), static_cast<uint32_t>(segmentEnd.size()));
  if (profile) queries = vk::createTimestampQueries(ctx.device, static_cast<uint32_t>(nodes.size() + 1));
  if (options.warmup) warmUp();
  record();
}

// lavapipe compiles a pipeline at its first dispatch (30-150 ms): pay it here, not in run().
void Executor::Impl::warmUp() {
  std::set<const vk::Pipeline*> seen;
  vk::Recorder rec(cmds[0]);
  rec.begin();
  for (const Step& s : steps.steps) {
    if (s.copy || !seen.insert(s.pipeline).second) continue;
    const uint32_t one[3] = {1, 1, 1};
    rec.dispatch(*s.pipeline, s.set, s.push.data(), one, s.reads, s.writes);
  }
  rec.end();
  ctx.submitAndWait(cmds[0]);
  VK_CHECK(vkResetCommandBuffer(cmds[0], 0));
}

// Segments run in submission order on one queue; each one's end() barrier makes its writes
// visible to the next, so tensors may cross segments like any other dependency.
void Executor::Impl::record() {
  size_t step = 0;
  for (size_t seg = 0; seg < cmds.size(); ++seg) {
    vk::Recorder rec(cmds[seg]);
    rec.begin();
    if (seg == 0) {
      if (queries.get()) rec.resetQueries(queries.get(), static_cast<uint32_t>(nodes.size() + 1));
      constexpr uint32_t kQuietNaN = 0x7fc00000u;
      if (poison)
        for (const auto& a : memory.arenas) rec.fill(a.range(), kQuietNaN);
      for (const IoSlot& in : memory.io.inputs) rec.copy(memory.stagingRange(in), memory.tensorRange[in.tensor]);
      if (queries.get()) rec.timestamp(queries.get(), 0);
    }
    for (; step < steps.steps.size() && static_cast<size_t>(steps.steps[step].node) < segmentEnd[seg]; ++step) {
      const Step& s = steps.steps[step];
      if (s.copy)
        rec.copy(s.reads[0], s.writes[0]);
      else
        rec.dispatch(*s.pipeline, s.set, s.push.data(), s.groups, s.reads, s.writes);
      const bool lastOfNode = step + 1 == steps.steps.size() || steps.steps[step + 1].node != s.node;
      if (queries.get() && lastOfNode) rec.timestamp(queries.get(), static_cast<uint32_t>(s.node + 1));
    }
    if (seg + 1 == cmds.size())
      for (const IoSlot& out : memory.io.outputs) rec.copy(memory.tensorRange[out.tensor], memory.stagingRange(out));
    rec.end();
  }
}

std::map<std::string, HostTensor> Executor::Impl::run(const std::map<std::string, HostTensor>& given,
                                                      const ProgressFn& progress) {
  const std::vector<IoSlot>& inputs = memory.io.inputs;
  auto inputNames = [&] {
    std::string s;
    for (const IoSlot& in : inputs) s += (s.empty() ? "" : ", ") + in.name;
    return s.empty() ? std::string("none") : s;
  };
  // Not a structured binding: Clang before 16 cannot capture one in a lambda.
  for (const auto& entry : given) {
    const std::string& name = entry.first;
    if (std::none_of(inputs.begin(), inputs.end(), [&](const IoSlot& in) { return in.name == name; }))
      throw Error(ErrorKind::InvalidArgument, "unknown input '" + name + "'; the graph's inputs are: " + inputNames());
  }
  for (const IoSlot& in : inputs) {
    auto it = given.find(in.name);
    if (it == given.end()) throw Error(ErrorKind::InvalidArgument, "input '" + in.name + "' was not given");
    const HostTensor& t = it->second;
    if (!(t.shape == in.shape))
      throw Error(ErrorKind::InvalidArgument,
                  "input '" + in.name + "' has shape " + t.shape.str() + ", expected " + in.shape.str());
    if (static_cast<int64_t>(t.data.size()) != t.shape.numel())
      throw Error(ErrorKind::InvalidArgument, "input '" + in.name + "' holds " + std::to_string(t.data.size()) +
                                                  " values for shape " + t.shape.str());
    ops::packNC4HW4(t, memory.stagingHost(in));
  }
  for (size_t seg = 0; seg < cmds.size(); ++seg) {
    ctx.submitAndWait(cmds[seg]);
    if (progress && !segmentLabel[seg].empty()) progress(segmentLabel[seg], seg + 1, cmds.size());
  }
  std::map<std::string, HostTensor> result;
  for (const IoSlot& out : memory.io.outputs) result[out.name] = ops::unpackNC4HW4(memory.stagingHost(out), out.shape);

  timings.clear();
  if (queries.get()) {
    std::vector<uint64_t> ts(nodes.size() + 1);
    VK_CHECK(vkGetQueryPoolResults(ctx.device, queries.get(), 0, static_cast<uint32_t>(ts.size()), ts.size() * 8, ts.data(), 8,
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    for (size_t i = 0; i < nodes.size(); ++i) {
      const double ms = static_cast<double>(ts[i + 1] - ts[i]) * ctx.info.timestampPeriodNs * 1e-6;
      timings.push_back({nodes[i].name, opKindName(nodes[i].op), ms, nodeFlops[i] * 1e-9});
    }
  }
  return result;
}

Executor::Executor(Context& context, const Graph& graph, const CompileOptions& options)
    : impl_(std::make_unique<Impl>(context.impl())) {
  impl_->compile(graph, options);
}

Executor::~Executor() = default;

std::map<std::string, HostTensor> Executor::run(const std::map<std::string, HostTensor>& inputs,
                                                 const ProgressFn& progress) {
  return impl_->run(inputs, progress);
}
const MemoryPlan& Executor::memoryPlan() const { return impl_->memory.plan; }
const std::vector<NodeTiming>& Executor::lastTimings() const { return impl_->timings; }
uint64_t Executor::weightBytes() const { return impl_->constants.bytes(); }
size_t Executor::pipelineCount() const { return impl_->steps.pipelines.size(); }

std::vector<std::string> Executor::shadersOf(const std::string& node) const {
  std::vector<std::string> names;
  for (const Step& s : impl_->steps.steps)
    if (impl_->nodes[s.node].name == node) names.push_back(s.copy ? "copy" : s.pipeline->desc.shader);
  return names;
}

}  // namespace cogstereo
