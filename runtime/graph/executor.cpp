// compile() runs the stages in order: kernels for every node, the constant pool, the binding
// limit check, device memory, constant upload, steps with their descriptor sets, warm-up and
// recording. run(): copy in, submit the frame, copy out.
#include "cogstereo/executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "cogstereo/error.hpp"
#include "graph/binding_limits.hpp"
#include "graph/command_buffer_plan.hpp"
#include "graph/compile_ahead.hpp"
#include "graph/constant_pool.hpp"
#include "graph/device_memory.hpp"
#include "graph/node_signature.hpp"
#include "graph/precision_plan.hpp"
#include "graph/recording.hpp"
#include "graph/step_builder.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"
#include "vk/device_info.hpp"
#include "vk/device_profile.hpp"
#include "vk/handles.hpp"
#include "vk/shader_registry.hpp"
#include "vk/size_text.hpp"

namespace cogstereo {

const char* precisionName(Precision p) { return p == Precision::FP16 ? "fp16" : "fp32"; }

using graph::IoSlot;

// Members that own Vulkan objects are declared in dependency order (vk/handles.hpp), so they
// are destroyed in the reverse: command buffers, pools, views, then memory.
struct Executor::Impl {
  Context::Impl& ctx;
  DeviceInfo device;  // what the planners see: the real device, or a profile over it
  std::vector<Graph::Node> nodes;
  std::vector<double> nodeFlops, nodeBytes;
  std::vector<std::string> nodeSignatures;
  std::vector<NodeTiming> timings;
  std::vector<CompileStage> compileStages;
  SubmissionLayout submission;
  WarmupReport warmup;
  std::vector<PipelineTiming> pipelineTimings;
  bool fp16Arithmetic = false;  // CompileOptions::fp16Arithmetic, resolved

  graph::ConstantPool constants;
  graph::PrecisionPlan precision;
  graph::DeviceMemory memory;
  graph::StepList steps;
  vk::CommandPool commandPool;  // per executor: executors may record on different threads
  graph::Recording recording;

  explicit Impl(Context::Impl& c) : ctx(c) {}
  ~Impl() { ctx.settleIfLost(); }  // a lost run's command buffers and memory may still be in use

  void compile(const Graph& graph, const CompileOptions& options);
  void warmUp(unsigned helperDevices);
  std::vector<ops::NodeKernels> planKernels(const Graph& graph, const CompileOptions& options, double budgetMs);
  void allocateMemory(const Graph& graph, const std::vector<ops::NodeKernels>& kernels);
  void packInputs(const std::map<std::string, HostTensor>& given) const;
  std::map<std::string, HostTensor> run(const std::map<std::string, HostTensor>& given, const ProgressFn& progress);
};

// Times the compile stages: each call to next() closes the stage running since the last one.
class StageClock {
 public:
  explicit StageClock(std::vector<CompileStage>& stages) : stages_(stages), start_(Clock::now()) {}
  void next(const char* name) {
    const auto now = Clock::now();
    stages_.push_back({name, std::chrono::duration<double, std::milli>(now - start_).count()});
    start_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::vector<CompileStage>& stages_;
  Clock::time_point start_;
};

void Executor::Impl::compile(const Graph& graph, const CompileOptions& options) {
  ctx.checkUsable();
  StageClock clock(compileStages);
  device = vk::profiledDevice(ctx.info, vk::effectiveProfile(options.deviceProfile));
  const double budgetMs = options.commandBufferBudgetMs.value_or(graph::defaultCommandBufferBudgetMs(device.type));
  if (!(budgetMs > 0.0))
    throw Error(ErrorKind::InvalidArgument,
                "command buffer budget " + std::to_string(budgetMs) + " ms: expected a positive time");
  nodes = graph.nodes();
  for (const Graph::Node& n : nodes) {
    const auto padded = [&](int t) {
      const Shape& sh = graph.tensors()[static_cast<size_t>(t)].shape;
      return 16.0 * static_cast<double>(sh.n * ((sh.c + 3) / 4) * sh.d * sh.h * sh.w);
    };
    double bytes = padded(n.output);
    for (int t : n.inputs) bytes += padded(t);
    nodeBytes.push_back(bytes);
    nodeSignatures.push_back(graph::nodeSignature(graph, static_cast<int>(nodeSignatures.size())));
  }
  commandPool = vk::createCommandPool(ctx.device, ctx.queueFamily);
  graph::IoSlots io = graph::findIoSlots(graph);
  std::vector<ops::NodeKernels> kernels = planKernels(graph, options, budgetMs);
  clock.next("plan kernels, prepare weights");
  precision = graph::planPrecision(graph, kernels, constants, options.precision, device);
  graph::chooseTensorReads(graph, kernels, constants, precision, device, options.tensorReads);
  graph::checkBindingLimits(graph, kernels, constants, precision, device);
  clock.next("precision, read paths, binding limits");
  // Weight segments of 256 MiB at most: within every device's maxMemoryAllocationSize (1 GiB at
  // least) and a small share of any heap. maxArenaBytes bounds them as it bounds activations.
  constants.layout(device.offsetAlignment(), options.maxArenaBytes
                                                 ? options.maxArenaBytes
                                                 : std::min<uint64_t>(256ull << 20, device.maxMemoryAllocationSize));
  memory = graph::planDeviceMemory(graph, kernels, precision, std::move(io), device.offsetAlignment(),
                                   options.maxArenaBytes ? options.maxArenaBytes : device.maxMemoryAllocationSize,
                                   ctx.allocator->alignment());
  allocateMemory(graph, kernels);
  clock.next("device memory");
  constants.upload(ctx, commandPool.get());
  clock.next("weight upload");
  std::vector<vk::PipelineDesc> pipelines;
  for (const ops::NodeKernels& k : kernels)
    for (const ops::KernelDispatch& d : k.dispatches)
      if (!d.copy) pipelines.push_back(d.pipeline);
  ctx.pipelines->createAll(pipelines, std::max(1u, std::thread::hardware_concurrency()));
  clock.next("pipelines");
  steps = graph::buildSteps(ctx, graph, kernels, constants, precision, memory, device);
  clock.next("descriptor sets");
  std::vector<graph::CommandBufferSpan> spans = graph::planCommandBuffers(
      steps.steps, graph::markSegmentEnds(graph), nodeFlops, nodeBytes, graph::assumedRate(device.type), budgetMs);
  recording = graph::Recording(ctx.device, commandPool.get(), graph, std::move(spans),
                               options.profile && ctx.info.timestamps, device.timelineSemaphore);
  submission = {recording.spans().size(), recording.submitsPerFrame(), recording.timeline(), budgetMs, 0.0};
  for (const graph::CommandBufferSpan& span : recording.spans())
    submission.longestEstimateMs = std::max(submission.longestEstimateMs, span.estimatedMs);
  for (const graph::AheadDispatch& d : steps.firstDispatches) {
    const vk::Pipeline& p = *steps.steps[d.step].pipeline;
    pipelineTimings.push_back({std::string(vk::shaderName(p.desc.shader)), p.desc.key(), p.createMs});
  }
  if (options.warmup.value_or(vk::compilesAtFirstDispatch(ctx.info)))
    warmUp(options.warmupHelpers.value_or(graph::defaultAheadDevices(ctx.info)));
  clock.next("warm-up dispatches");
  recording.record(steps.steps, memory, options.poisonMemory);
  clock.next("recording");
}

// Each pipeline's first step dispatched once, on its own, and timed. With helper devices, those
// the graph's device does not reach first are compiled by the helpers and then run together.
void Executor::Impl::warmUp(unsigned helperDevices) {
  const std::vector<graph::AheadDispatch>& first = steps.firstDispatches;
  const graph::AheadReport r = graph::compileAhead(ctx, first, helperDevices, [&](size_t i) {
    const size_t step[1] = {first[i].step};
    recording.warmUp(ctx, steps.steps, step);
  });
  warmup = {true, r.devices, r.byHelpers.size(), r.failure};
  std::vector<size_t> rest;
  for (size_t i : r.byHelpers) {
    rest.push_back(first[i].step);
    pipelineTimings[i].onHelper = true;
  }
  for (size_t i = 0; i < first.size(); ++i) pipelineTimings[i].firstDispatchMs = r.dispatchMs[i];
  if (!rest.empty()) recording.warmUp(ctx, steps.steps, rest);
}

// The weights' and activations' device memory. A graph larger than the heap is refused before
// anything is allocated; one that fits the heap but not what is left of it fails at the
// allocation that runs out, and whatever was allocated before is freed as the Impl goes.
void Executor::Impl::allocateMemory(const Graph& graph, const std::vector<ops::NodeKernels>& kernels) {
  using vk::sizeText;
  const vk::Allocator& allocator = *ctx.allocator;
  const uint64_t weights = constants.bytes(), activations = memory.plan.totalBytes();
  const uint64_t io = allocator.stagingInDeviceHeap() ? memory.stagingBytes : 0;
  const std::string needs = "the graph needs " + sizeText(weights + activations + io) + " of device memory (weights " +
                            sizeText(weights) + ", activations " + sizeText(activations) +
                            (io ? ", input/output " + sizeText(io) : "") + ")";
  if (weights + activations + io > allocator.capacity(vk::MemoryUsage::Device))
    throw Error(ErrorKind::OutOfMemory,
                needs + ", more than the device's " + allocator.heapText(vk::MemoryUsage::Device) + " holds");
  try {
    constants.allocate(*ctx.allocator);
    graph::allocateDeviceMemory(*ctx.allocator, graph, kernels, precision, memory);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::OutOfMemory) throw;
    throw Error(ErrorKind::OutOfMemory, needs + ": " + e.what());
  }
}

// Every node's kernels; their prepared constants go to the constant pool.
std::vector<ops::NodeKernels> Executor::Impl::planKernels(const Graph& graph, const CompileOptions& options,
                                                          double budgetMs) {
  ops::PlanOptions popt;
  popt.device = &device;
  popt.useSharedMemory = options.useSharedMemory.value_or(device.preferSharedMemory());
  popt.subgroupGemm = options.subgroupGemm;
  popt.winograd = options.winograd;
  popt.maxScratchBytes = options.maxArenaBytes;
  popt.precision = options.precision;
  popt.fp16Arithmetic = fp16Arithmetic = graph::fp16Arithmetic(options, device);
  // A layer longer than the command-buffer budget is split over several dispatches, so that the
  // command-buffer plan can keep each piece within it.
  if (std::isfinite(budgetMs)) popt.maxDispatchGflop = budgetMs * graph::assumedRate(device.type).gflops * 1e-3;
  std::vector<ops::NodeKernels> kernels;
  for (size_t i = 0; i < nodes.size(); ++i) {
    kernels.push_back(ops::planNode(graph, static_cast<int>(i), popt));
    nodeFlops.push_back(kernels.back().flops);
    constants.add(graph, static_cast<int>(i), kernels.back());
  }
  return kernels;
}

void Executor::Impl::packInputs(const std::map<std::string, HostTensor>& given) const {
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
}

std::map<std::string, HostTensor> Executor::Impl::run(const std::map<std::string, HostTensor>& given,
                                                      const ProgressFn& progress) {
  ctx.checkUsable();
  packInputs(given);
  recording.submit(ctx, progress);
  std::map<std::string, HostTensor> result;
  for (const IoSlot& out : memory.io.outputs) result[out.name] = ops::unpackNC4HW4(memory.stagingHost(out), out.shape);

  timings.clear();
  const std::vector<double> ms = recording.nodeMilliseconds(ctx);
  for (size_t i = 0; i < ms.size(); ++i)
    timings.push_back(
        {nodes[i].name, opKindName(nodes[i].op), ms[i], nodeFlops[i] * 1e-9, nodeBytes[i] * 1e-9, nodeSignatures[i]});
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
const std::vector<CompileStage>& Executor::compileStages() const { return impl_->compileStages; }
bool Executor::fp16Arithmetic() const { return impl_->fp16Arithmetic; }
size_t Executor::pipelineCount() const { return impl_->steps.pipelines.size(); }
const SubmissionLayout& Executor::submission() const { return impl_->submission; }
const WarmupReport& Executor::warmup() const { return impl_->warmup; }
const std::vector<PipelineTiming>& Executor::pipelineTimings() const { return impl_->pipelineTimings; }

std::vector<std::string> Executor::shadersOf(const std::string& node) const {
  std::vector<std::string> names;
  for (const graph::Step& s : impl_->steps.steps)
    if (impl_->nodes[s.node].name == node)
      names.push_back(s.copy ? "copy" : std::string(vk::shaderName(s.pipeline->desc.shader)));
  return names;
}

}  // namespace cogstereo
