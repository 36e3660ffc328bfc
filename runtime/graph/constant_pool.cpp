#include "graph/constant_pool.hpp"

#include <algorithm>
#include <cstring>

#include "graph/byte_sizes.hpp"
#include "graph/half_float.hpp"
#include "graph/staged_upload.hpp"
#include "ops/layout.hpp"

namespace cogstereo::graph {

namespace {
// FNV-1a over the words of a blob: a cheap key for finding identical prepared constants.
uint64_t hashWords(const std::vector<float>& data) {
  uint64_t h = 1469598103934665603ull;
  for (float f : data) {
    uint32_t w;
    std::memcpy(&w, &f, sizeof(w));
    h = (h ^ w) * 1099511628211ull;
  }
  return h;
}
}  // namespace

void ConstantPool::add(const Graph& graph, int node, ops::NodeKernels& kernels) {
  preparedBlob_.resize(node + 1);
  for (ops::PreparedBlob& p : kernels.prepared) {
    size_t blob = 0;
    if (p.key.empty()) {
      blob = addPrepared(p.make());
    } else {
      auto [it, added] = preparedByKey_.emplace(p.key, 0);
      if (added) it->second = addPrepared(p.make());
      blob = it->second;
    }
    blobs_[blob].keepFp32 = blobs_[blob].keepFp32 || p.keepFp32;
    preparedBlob_[node].push_back(blob);
  }
  kernels.prepared.clear();
  for (const auto& d : kernels.dispatches)
    for (const auto& b : d.bindings) {
      const Graph::TensorInfo* info =
          b.source == ops::KernelBinding::Source::Tensor ? &graph.tensors()[b.index] : nullptr;
      if (!info || info->kind != TensorKind::Constant || constantBlob_.count(b.index)) continue;
      std::vector<float> packed(static_cast<size_t>(ops::packedTexels(info->shape) * 4));
      ops::packNC4HW4(graph.constants().at(b.index), packed.data());
      constantBlob_[b.index] = addBlob(std::move(packed));
    }
}

size_t ConstantPool::addPrepared(std::vector<float>&& data) {
  const uint64_t hash = hashWords(data);
  const auto [first, last] = preparedByHash_.equal_range(hash);
  for (auto it = first; it != last; ++it) {
    const std::vector<float>& kept = blobs_[it->second].data;
    if (kept.size() == data.size() && std::memcmp(kept.data(), data.data(), data.size() * sizeof(float)) == 0)
      return it->second;
  }
  preparedByHash_.emplace(hash, blobs_.size());
  return addBlob(std::move(data));
}

size_t ConstantPool::addBlob(std::vector<float>&& data) {
  Blob blob;
  blob.floats = data.size();
  blob.data = std::move(data);
  blobs_.push_back(std::move(blob));
  return blobs_.size() - 1;
}

void ConstantPool::layout(uint64_t alignment, uint64_t maxSegmentBytes) {
  for (Blob& b : blobs_) {
    const uint64_t size = alignUp(b.bytes(), alignment);
    if (segmentBytes_.empty() || (segmentBytes_.back() > 0 && segmentBytes_.back() + size > maxSegmentBytes))
      segmentBytes_.push_back(0);
    b.segment = segmentBytes_.size() - 1;
    b.offset = segmentBytes_.back();
    segmentBytes_.back() += size;
    bytes_ += size;
  }
}

void ConstantPool::allocate(vk::Allocator& allocator) {
  for (size_t s = 0; s < segmentBytes_.size(); ++s)
    memory_.emplace_back(allocator, segmentBytes_[s], vk::MemoryUsage::Device,
                         "weights, part " + std::to_string(s + 1) + " of " + std::to_string(segmentBytes_.size()));
}

void ConstantPool::upload(Context::Impl& ctx, VkCommandPool commandPool) {
  if (memory_.empty()) return;
  // The bytes as stored: the floats, or their fp16 conversions.
  std::vector<uint16_t> halves;
  const auto storedBytes = [&](const Blob& b) -> const void* {
    if (!b.half) return b.data.data();
    halves = floatsToHalves(b.data);
    return halves.data();
  };
  if (memory_[0]->mapped) {  // host-visible device memory (lavapipe, UMA, resizable BAR): write in place
    for (const Blob& b : blobs_)
      std::memcpy(static_cast<char*>(memory_[b.segment]->mapped) + b.offset, storedBytes(b), b.bytes());
  } else {  // discrete GPUs: through staging, many blobs per submission (staged_upload.hpp)
    StagedUpload staged(ctx, commandPool);
    for (size_t i = 0; i < blobs_.size(); ++i) staged.write(storedBytes(blobs_[i]), blobs_[i].bytes(), rangeOf(i));
    staged.finish();
  }
  // The device copy is all the kernels read; only sizes and offsets are needed from here on.
  for (Blob& b : blobs_) b.data = {};
  preparedByHash_.clear();
  preparedByKey_.clear();
}

vk::BufferRange ConstantPool::rangeOf(size_t blob) const {
  const Blob& b = blobs_[blob];
  return {memory_[b.segment]->buffer, memory_[b.segment]->offset + b.offset, b.bytes()};
}

std::optional<size_t> ConstantPool::blobOf(const Graph& graph, int node, const ops::KernelBinding& binding) const {
  using Source = ops::KernelBinding::Source;
  if (binding.source == Source::Prepared) return preparedBlob_[node][binding.index];
  if (binding.source == Source::Tensor && graph.tensors()[binding.index].kind == TensorKind::Constant)
    return constantBlob_.at(binding.index);
  return std::nullopt;
}

}  // namespace cogstereo::graph
