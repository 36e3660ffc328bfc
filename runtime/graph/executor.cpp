// compile(): plan kernels and memory, upload constants, build pipelines and descriptor sets,
// warm up, record one command buffer. run(): copy in, submit once, copy out.
#include "cogstereo/executor.hpp"

#include <algorithm>
#include <cstring>
#include <set>

#include "cogstereo/error.hpp"
#include "graph/constant_pool.hpp"
#include "graph/device_memory.hpp"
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

namespace {
struct Step {
  int node = -1;
  bool copy = false;  // a buffer copy from reads[0] to writes[0], no pipeline
  const vk::Pipeline* pipeline = nullptr;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::vector<uint32_t> push;
  uint32_t groups[3] = {1, 1, 1};
  std::vector<vk::BufferRange> reads, writes;
};
}  // namespace

// Members that own Vulkan objects are declared in dependency order (vk/handles.hpp), so they
// are destroyed in the reverse: command buffers, pools, views, then memory.
struct Executor::Impl {
  Context::Impl& ctx;
  std::vector<Graph::TensorInfo> tensors;
  std::vector<Graph::Node> nodes;
  std::vector<double> nodeFlops;
  bool profile = false;
  bool poison = false;

  graph::ConstantPool constants;
  graph::DeviceMemory memory;

  std::vector<vk::BufferView> views;
  vk::DescriptorPool pool;  // declared after the views: its sets name them
  std::vector<Step> steps;
  std::set<const vk::Pipeline*> pipelines;
  vk::QueryPool queries;
  vk::CommandPool commandPool;  // per executor: executors may record on different threads
  // One command buffer per segment between the graph's marks (one when it has none).
  vk::CommandBuffers cmds;
  std::vector<size_t> segmentEnd;  // node count at the end of each segment
  std::vector<std::string> segmentLabel;
  std::vector<NodeTiming> timings;

  explicit Impl(Context::Impl& c) : ctx(c) {}

  void compile(const Graph& graph, const CompileOptions& options);
  void checkBinding(const Step& step, const std::string& what, uint64_t bytes, vk::BindingType type) const;
  void warmUp();
  void record();
  std::map<std::string, HostTensor> run(const std::map<std::string, HostTensor>& given, const ProgressFn& progress);
};

void Executor::Impl::checkBinding(const Step& step, const std::string& what, uint64_t bytes, vk::BindingType type) const {
  const DeviceInfo& dev = ctx.info;
  const std::string& node = nodes[step.node].name;
  if (type == vk::BindingType::StorageBuffer && bytes > dev.maxStorageBufferRange)
    throw Error(ErrorKind::Unsupported, "node '" + node + "' writes " + what + " of " + std::to_string(bytes) +
                                            " bytes through one storage binding, but the device allows " +
                                            std::to_string(dev.maxStorageBufferRange) +
                                            " (maxStorageBufferRange); use a smaller input or split the tensor");
  if (type == vk::BindingType::TexelBuffer && bytes / 16 > dev.maxTexelBufferElements)
    throw Error(ErrorKind::Unsupported, "node '" + node + "' reads " + what + " of " + std::to_string(bytes / 16) +
                                            " texels through one texel buffer, but the device allows " +
                                            std::to_string(dev.maxTexelBufferElements) +
                                            " (maxTexelBufferElements); use a smaller input or split the tensor");
}

void Executor::Impl::compile(const Graph& graph, const CompileOptions& options) {
  tensors = graph.tensors();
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
  // 2. Constants, in one range.
  constants.allocate(*ctx.allocator);

  // 3. Steps, with binding limits checked before anything large is allocated.
  size_t texelDescriptors = 0, storageDescriptors = 0;
  for (size_t i = 0; i < nodes.size(); ++i)
    for (const auto& d : kernels[i].dispatches) {
      Step s;
      s.node = static_cast<int>(i);
      s.copy = d.copy;
      for (size_t b = 0; b < d.bindings.size() && !d.copy; ++b) {
        const auto& kb = d.bindings[b];
        using Source = ops::KernelBinding::Source;
        const uint64_t bytes = kb.byteSize                    ? kb.byteSize
                               : kb.source == Source::Tensor  ? static_cast<uint64_t>(ops::packedBytes(tensors[kb.index].shape))
                               : kb.source == Source::Scratch ? kernels[i].scratchBytes[kb.index]
                                                              : constants.preparedBytes(static_cast<int>(i), kb.index);
        const std::string what = kb.source == Source::Tensor    ? "tensor '" + tensors[kb.index].name + "' (" + tensors[kb.index].shape.str() + ")"
                                 : kb.source == Source::Scratch ? "its scratch memory"
                                                                : "its prepared weights";
        checkBinding(s, what, bytes, d.pipeline.bindings[b]);
        (d.pipeline.bindings[b] == vk::BindingType::TexelBuffer ? texelDescriptors : storageDescriptors)++;
      }
      steps.push_back(std::move(s));
    }

  // 4. Memory: activations by lifetime, then staging for inputs and outputs.
  memory = graph::allocateDeviceMemory(ctx, graph, kernels, std::move(io), options.maxArenaBytes);
  constants.upload(ctx, commandPool.get());

  // 5. Pipelines and descriptor sets.
  std::vector<VkDescriptorPoolSize> sizes;
  if (texelDescriptors) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, static_cast<uint32_t>(texelDescriptors)});
  if (storageDescriptors) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, static_cast<uint32_t>(storageDescriptors)});
  if (!steps.empty()) pool = vk::createDescriptorPool(ctx.device, static_cast<uint32_t>(steps.size()), sizes);
  size_t stepIndex = 0;
  for (size_t i = 0; i < nodes.size(); ++i)
    for (auto& d : kernels[i].dispatches) {
      Step& s = steps[stepIndex++];
      auto rangeOf = [&](const ops::KernelBinding& kb) {
        using Source = ops::KernelBinding::Source;
        vk::BufferRange r = kb.source == Source::Prepared  ? constants.preparedRange(static_cast<int>(i), kb.index)
                            : kb.source == Source::Scratch ? memory.scratchRange[i][kb.index]
                            : tensors[kb.index].kind == TensorKind::Constant ? constants.constantRange(kb.index)
                                                                             : memory.tensorRange[kb.index];
        if (kb.byteSize) {
          r.offset += kb.byteOffset;
          r.size = kb.byteSize;
        }
        return r;
      };
      if (d.copy) {
        s.reads = {rangeOf(d.bindings.at(0))};
        s.writes = {rangeOf(d.bindings.at(1))};
        continue;
      }
      s.pipeline = &ctx.pipelines->get(d.pipeline);
      pipelines.insert(s.pipeline);
      s.push = d.push;
      std::copy(d.groups, d.groups + 3, s.groups);
      VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      ai.descriptorPool = pool.get();
      ai.descriptorSetCount = 1;
      ai.pSetLayouts = &s.pipeline->setLayout;
      VK_CHECK(vkAllocateDescriptorSets(ctx.device, &ai, &s.set));
      std::vector<VkWriteDescriptorSet> writes(d.bindings.size());
      std::vector<VkDescriptorBufferInfo> bufferInfo(d.bindings.size());
      std::vector<VkBufferView> viewInfo(d.bindings.size());
      for (size_t b = 0; b < d.bindings.size(); ++b) {
        const auto& kb = d.bindings[b];
        const vk::BufferRange r = rangeOf(kb);
        (kb.write ? s.writes : s.reads).push_back(r);
        writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[b].dstSet = s.set;
        writes[b].dstBinding = static_cast<uint32_t>(b);
        writes[b].descriptorCount = 1;
        if (d.pipeline.bindings[b] == vk::BindingType::TexelBuffer) {
          views.push_back(vk::createTexelView(ctx.device, r));
          viewInfo[b] = views.back().get();
          writes[b].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
          writes[b].pTexelBufferView = &viewInfo[b];
        } else {
          bufferInfo[b] = {r.buffer, r.offset, r.size};
          writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
          writes[b].pBufferInfo = &bufferInfo[b];
        }
      }
      vkUpdateDescriptorSets(ctx.device, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
    }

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
  for (const Step& s : steps) {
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
    for (; step < steps.size() && static_cast<size_t>(steps[step].node) < segmentEnd[seg]; ++step) {
      const Step& s = steps[step];
      if (s.copy)
        rec.copy(s.reads[0], s.writes[0]);
      else
        rec.dispatch(*s.pipeline, s.set, s.push.data(), s.groups, s.reads, s.writes);
      const bool lastOfNode = step + 1 == steps.size() || steps[step + 1].node != s.node;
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
size_t Executor::pipelineCount() const { return impl_->pipelines.size(); }

std::vector<std::string> Executor::shadersOf(const std::string& node) const {
  std::vector<std::string> names;
  for (const Step& s : impl_->steps)
    if (impl_->nodes[s.node].name == node) names.push_back(s.copy ? "copy" : s.pipeline->desc.shader);
  return names;
}

}  // namespace cogstereo
