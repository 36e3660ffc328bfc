#include "bench/peaks.hpp"

#include <algorithm>
#include <cstring>
#include <chrono>
#include <functional>
#include <map>

#include "cogstereo/error.hpp"
#include "vk/check.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"
#include "vk/pipeline.hpp"
#include "vk/shader_interface.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::bench {

namespace {

using Clock = std::chrono::steady_clock;

// One command buffer and two timestamps: records some work between them, submits and waits.
class TimedSubmit {
 public:
  explicit TimedSubmit(Context::Impl& ci)
      : ci_(ci),
        pool_(vk::createCommandPool(ci.device, ci.queueFamily)),
        cmds_(ci.device, pool_.get(), 1),
        queries_(vk::createTimestampQueries(ci.device, 2)) {}

  // Milliseconds between the timestamps (wall clock around the submission on a device without
  // timestamp queries).
  double run(const std::function<void(VkCommandBuffer)>& work) {
    const VkCommandBuffer cmd = cmds_[0];
    VK_CHECK(vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
    // The previous submission's writes before this one's accesses: submissions alone do not
    // order memory on the device.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
    const bool ts = ci_.info.timestamps;
    if (ts) {
      vkCmdResetQueryPool(cmd, queries_.get(), 0, 2);
      vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_.get(), 0);
    }
    work(cmd);
    if (ts) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_.get(), 1);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER};  // what the host reads back after the fence
    toHost.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
    toHost.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr,
                         0, nullptr);
    VK_CHECK(vkEndCommandBuffer(cmd));
    const auto t0 = Clock::now();
    ci_.submitAndWait(cmd, "a peak-rate kernel");
    const double wall = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (!ts) return wall;
    uint64_t stamps[2] = {};
    VK_CHECK(vkGetQueryPoolResults(ci_.device, queries_.get(), 0, 2, sizeof stamps, stamps, sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    return static_cast<double>(stamps[1] - stamps[0]) * ci_.info.timestampPeriodNs * 1e-6;
  }

 private:
  Context::Impl& ci_;
  vk::CommandPool pool_;
  vk::CommandBuffers cmds_;
  vk::QueryPool queries_;
};

// A bench shader's pipeline with its one descriptor set over the given ranges.
class BoundKernel {
 public:
  BoundKernel(Context::Impl& ci, vk::Shader shader, vk::Reads reads, const std::map<std::string, uint32_t>& spec,
              const std::vector<vk::BufferRange>& ranges) {
    const vk::ShaderInterface& iface = vk::shaderInterface(shader, reads);
    vk::PipelineDesc desc{shader, reads, {}, iface.bindings, iface.pushBytes};
    for (const auto& s : iface.spec) desc.spec.push_back(spec.count(s.name) ? spec.at(s.name) : s.defaultBits);
    pipeline_ = &ci.pipelines->get(desc);
    const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 4},
                                          {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4}};
    pool_ = vk::createDescriptorPool(ci.device, 1, sizes);
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool_.get();
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &pipeline_->setLayout;
    VK_CHECK(vkAllocateDescriptorSets(ci.device, &ai, &set_));
    std::vector<VkDescriptorBufferInfo> infos(ranges.size());
    std::vector<VkBufferView> views(ranges.size(), VK_NULL_HANDLE);
    std::vector<VkWriteDescriptorSet> writes;
    for (size_t i = 0; i < ranges.size(); ++i) {
      VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w.dstSet = set_;
      w.dstBinding = static_cast<uint32_t>(i);
      w.descriptorCount = 1;
      if (iface.bindings.at(i) == vk::BindingType::TexelBuffer) {
        views_.push_back(vk::createTexelView(ci.device, ranges[i]));
        views[i] = views_.back().get();
        w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        w.pTexelBufferView = &views[i];
      } else {
        infos[i] = {ranges[i].buffer, ranges[i].offset, ranges[i].size};
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &infos[i];
      }
      writes.push_back(w);
    }
    vkUpdateDescriptorSets(ci.device, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  }

  void dispatch(VkCommandBuffer cmd, uint32_t groups, const void* push, uint32_t pushBytes) const {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_->pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_->layout, 0, 1, &set_, 0, nullptr);
    if (pushBytes) vkCmdPushConstants(cmd, pipeline_->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
    vkCmdDispatch(cmd, groups, 1, 1);
  }

 private:
  const vk::Pipeline* pipeline_ = nullptr;
  std::vector<vk::BufferView> views_;  // before the pool: the set names them
  vk::DescriptorPool pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

constexpr uint32_t kGroupSize = 64;

Summary repeat(int reps, const std::function<double()> measure) {
  measure();  // the first run compiles (lavapipe JITs at first dispatch) and touches the memory
  std::vector<double> v;
  for (int i = 0; i < reps; ++i) v.push_back(measure());
  return summarize(v);
}

// Multiply-add throughput of bench_fma or bench_fma16 (64 flops per invocation and round),
// writing one vec4 per invocation into `out`: the dispatch grows until it runs for 20 ms, so
// that fixed costs do not count.
Summary fmaGflops(Context::Impl& ci, TimedSubmit& gpu, vk::Shader shader, const vk::BufferRange& out, int reps) {
  const uint32_t iterations = 1024;
  const uint64_t texels = out.size / 16;
  const BoundKernel fma(ci, shader, vk::Reads::Texel, {{"local_size_x", kGroupSize}, {"ITERATIONS", iterations}},
                        {out});
  const float seed = 0.0f;
  uint32_t groups = 16;
  const uint32_t maxGroups = std::min<uint64_t>(ci.info.maxComputeWorkGroupCount[0], texels / kGroupSize);
  auto run = [&] { return gpu.run([&](VkCommandBuffer cmd) { fma.dispatch(cmd, groups, &seed, sizeof seed); }); };
  run();
  while (groups < maxGroups && run() < 20.0) groups = std::min(maxGroups, groups * 2);
  const double flops = double(groups) * kGroupSize * iterations * 64.0;
  return repeat(reps, [&] { return flops / (run() * 1e-3) * 1e-9; });
}

}  // namespace

std::string fp16Unavailable(const Context& context) {
  if (!context.device().shaderFloat16) return "the device has no fp16 arithmetic (shaderFloat16)";
  if (!vk::shaderBuilt(vk::Shader::bench_fma16)) return "this build's glslang could not compile bench_fma16";
  return "";
}

Peaks measurePeaks(Context& context, int reps, uint64_t bufferBytes) {
  if (reps < 1) throw Error(ErrorKind::InvalidArgument, "peaks need at least one repetition");
  Context::Impl& ci = context.impl();
  const DeviceInfo& dev = ci.info;
  bufferBytes = std::min<uint64_t>({bufferBytes, dev.maxStorageBufferRange, dev.maxMemoryAllocationSize / 2});
  bufferBytes -= bufferBytes % 4096;
  const uint32_t texels = static_cast<uint32_t>(bufferBytes / 16);
  // Texel reads as the kernels use them where the buffer fits one texel binding.
  const vk::Reads reads = texels <= dev.maxTexelBufferElements ? vk::Reads::Texel : vk::Reads::Storage;
  Peaks p;
  p.timestamps = dev.timestamps;
  TimedSubmit gpu(ci);
  vk::OwnedAllocation a(*ci.allocator, bufferBytes, vk::MemoryUsage::Device, "bench source");
  vk::OwnedAllocation b(*ci.allocator, bufferBytes, vk::MemoryUsage::Device, "bench destination");
  vk::OwnedAllocation staging(*ci.allocator, bufferBytes, vk::MemoryUsage::Staging, "bench staging");
  gpu.run([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, a->buffer, a->offset, bufferBytes, 0); });

  p.fp32Gflops = fmaGflops(ci, gpu, vk::Shader::bench_fma, b.range(), reps);
  p.fp16Missing = fp16Unavailable(context);
  if (p.fp16Missing.empty()) p.fp16Gflops = fmaGflops(ci, gpu, vk::Shader::bench_fma16, b.range(), reps);
  {  // device memory: copy (read + write) and read
    const int32_t total = static_cast<int32_t>(texels);
    const uint32_t perInvocation = 8;
    const uint32_t groups = (texels + kGroupSize * perInvocation - 1) / (kGroupSize * perInvocation);
    const BoundKernel copy(ci, vk::Shader::bench_copy, reads,
                           {{"local_size_x", kGroupSize}, {"PER_INVOCATION", perInvocation}, {"COPY", 1}},
                           {a.range(), b.range()});
    const BoundKernel read(ci, vk::Shader::bench_copy, reads,
                           {{"local_size_x", kGroupSize}, {"PER_INVOCATION", perInvocation}, {"COPY", 0}},
                           {a.range(), b.range()});
    const auto bandwidth = [&](const BoundKernel& k, double bytes) {
      return repeat(reps, [&] {
        return bytes / (gpu.run([&](VkCommandBuffer cmd) { k.dispatch(cmd, groups, &total, sizeof total); }) * 1e-3) *
               1e-9;
      });
    };
    p.copyGBps = bandwidth(copy, 2.0 * static_cast<double>(bufferBytes));
    p.readGBps = bandwidth(read, static_cast<double>(bufferBytes) * (1.0 + 1.0 / perInvocation));
  }
  {  // host-device transfer through staging memory
    const auto transfer = [&](const vk::Allocation& from, const vk::Allocation& to) {
      return repeat(reps, [&] {
        const VkBufferCopy region{from.offset, to.offset, bufferBytes};
        return static_cast<double>(bufferBytes) / (gpu.run([&](VkCommandBuffer cmd) {
                 vkCmdCopyBuffer(cmd, from.buffer, to.buffer, 1, &region);
               }) * 1e-3) *
               1e-9;
      });
    };
    p.uploadGBps = transfer(*staging, *a);
    p.downloadGBps = transfer(*a, *staging);
  }
  {  // fixed costs
    const int32_t none = 0;
    const BoundKernel empty(ci, vk::Shader::bench_copy, reads, {{"local_size_x", kGroupSize}, {"COPY", 1}},
                            {a.range(), b.range()});
    p.emptyDispatchUs = repeat(
        reps, [&] { return 1e3 * gpu.run([&](VkCommandBuffer cmd) { empty.dispatch(cmd, 1, &none, sizeof none); }); });
    vk::CommandPool pool = vk::createCommandPool(ci.device, ci.queueFamily);
    vk::CommandBuffers cmds(ci.device, pool.get(), 1);
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    VK_CHECK(vkBeginCommandBuffer(cmds[0], &begin));
    VK_CHECK(vkEndCommandBuffer(cmds[0]));
    p.submitToFenceUs = repeat(reps, [&] {
      const auto t0 = Clock::now();
      ci.submitAndWait(cmds[0], "an empty command buffer");
      return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    });
  }
  return p;
}

namespace {

// `bytes` of device memory holding `values` (zeros past them), and a way to read it back.
class DeviceFloats {
 public:
  DeviceFloats(Context::Impl& ci, TimedSubmit& gpu, size_t floats, const std::vector<float>& values = {})
      : gpu_(gpu),
        bytes_(std::max<size_t>(16, floats * sizeof(float))),
        device_(*ci.allocator, bytes_, vk::MemoryUsage::Device, "bench test buffer"),
        staging_(*ci.allocator, bytes_, vk::MemoryUsage::Staging, "bench test staging") {
    std::memset(staging_->mapped, 0, bytes_);
    std::memcpy(staging_->mapped, values.data(), std::min(bytes_, values.size() * sizeof(float)));
    copy(*staging_, *device_);
  }
  vk::BufferRange range() const { return device_.range(); }
  std::vector<float> read() {
    copy(*device_, *staging_);
    std::vector<float> out(bytes_ / sizeof(float));
    std::memcpy(out.data(), staging_->mapped, bytes_);
    return out;
  }

 private:
  void copy(const vk::Allocation& from, const vk::Allocation& to) {
    const VkBufferCopy region{from.offset, to.offset, bytes_};
    gpu_.run([&](VkCommandBuffer cmd) { vkCmdCopyBuffer(cmd, from.buffer, to.buffer, 1, &region); });
  }
  TimedSubmit& gpu_;
  size_t bytes_;
  vk::OwnedAllocation device_, staging_;
};

}  // namespace

std::vector<float> benchCopyOutput(Context& context, const std::vector<float>& input, bool copy, uint32_t perInvocation,
                                   uint32_t groups) {
  Context::Impl& ci = context.impl();
  TimedSubmit gpu(ci);
  const int32_t total = static_cast<int32_t>(input.size() / 4);
  DeviceFloats src(ci, gpu, input.size(), input), dst(ci, gpu, input.size());
  const vk::Reads reads =
      static_cast<uint64_t>(total) <= ci.info.maxTexelBufferElements ? vk::Reads::Texel : vk::Reads::Storage;
  const BoundKernel k(ci, vk::Shader::bench_copy, reads,
                      {{"local_size_x", kGroupSize}, {"PER_INVOCATION", perInvocation}, {"COPY", copy ? 1u : 0u}},
                      {src.range(), dst.range()});
  gpu.run([&](VkCommandBuffer cmd) { k.dispatch(cmd, groups, &total, sizeof total); });
  return dst.read();
}

std::vector<float> benchFmaOutput(Context& context, uint32_t groups, uint32_t iterations, bool fp16) {
  if (fp16)
    if (const std::string why = fp16Unavailable(context); !why.empty()) throw Error(ErrorKind::Unsupported, why);
  Context::Impl& ci = context.impl();
  TimedSubmit gpu(ci);
  DeviceFloats out(ci, gpu, size_t{groups} * kGroupSize * 4);
  const BoundKernel fma(ci, fp16 ? vk::Shader::bench_fma16 : vk::Shader::bench_fma, vk::Reads::Texel,
                        {{"local_size_x", kGroupSize}, {"ITERATIONS", iterations}}, {out.range()});
  const float seed = 0.0f;
  gpu.run([&](VkCommandBuffer cmd) { fma.dispatch(cmd, groups, &seed, sizeof seed); });
  return out.read();
}

}  // namespace cogstereo::bench
