#pragma once
// The constant pool: every constant the kernels of a graph read, in a few device allocations
// (segments of bounded size, so that DAv2-L's 1.3 GB of weights fits devices whose
// maxMemoryAllocationSize is the 1 GiB minimum). Graph
// constants that a kernel binds directly are packed NC4HW4, once per tensor. Blobs that ops
// prepare (weights in the layout a kernel reads) are kept once per content: a loop such as
// IGEV's 32 GRU iterations has a node per iteration, each preparing the same weights.
// Use: add() every node, layout(), allocate(), upload(); ranges are valid from allocate() on.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "cogstereo/graph.hpp"
#include "ops/ops.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"

namespace cogstereo::graph {

class ConstantPool {
 public:
  // Takes the node's prepared blobs (kernels.prepared is left empty): a keyed blob is computed
  // only the first time its key comes, and any blob whose bits an earlier one has is kept
  // once. Packs each graph constant that its dispatches bind and no earlier node bound.
  void add(const Graph& graph, int node, ops::NodeKernels& kernels);
  uint64_t preparedBytes(int node, int index) const { return blobs_[preparedBlob_[node][index]].bytes(); }

  // The blob a binding of the node reads (prepared data or a graph constant); none for other
  // tensors and scratch. Blobs are shared, so a blob's precision holds for all its readers.
  std::optional<size_t> blobOf(const Graph& graph, int node, const ops::KernelBinding& binding) const;
  size_t blobCount() const { return blobs_.size(); }
  // Stores the blob as fp16 (before allocate()): half the bytes, converted at upload.
  void setHalf(size_t blob) { blobs_[blob].half = true; }
  bool half(size_t blob) const { return blobs_[blob].half; }
  bool keepsFp32(size_t blob) const { return blobs_[blob].keepFp32; }  // an op asked (PreparedBlob::keepFp32)

  // Lays the blobs out at multiples of alignment (the planned device's offsetAlignment()) in
  // segments of at most maxSegmentBytes (a blob larger than that gets one of its own); bytes()
  // is known from here on.
  void layout(uint64_t alignment, uint64_t maxSegmentBytes);
  // Allocates each segment's device memory.
  void allocate(vk::Allocator& allocator);
  // Writes the blobs to the device and drops their host copies.
  void upload(Context::Impl& ctx, VkCommandPool commandPool);

  uint64_t bytes() const { return bytes_; }
  size_t segments() const { return memory_.size(); }
  vk::BufferRange preparedRange(int node, int index) const { return rangeOf(preparedBlob_[node][index]); }
  vk::BufferRange constantRange(int tensor) const { return rangeOf(constantBlob_.at(tensor)); }

 private:
  struct Blob {
    std::vector<float> data;
    uint64_t floats = 0, offset = 0;  // offset within its segment
    size_t segment = 0;
    bool half = false, keepFp32 = false;
    uint64_t bytes() const { return floats * (half ? 2 : 4); }
  };
  size_t addPrepared(std::vector<float>&& data);
  size_t addBlob(std::vector<float>&& data);
  vk::BufferRange rangeOf(size_t blob) const;

  std::vector<Blob> blobs_;
  std::unordered_multimap<uint64_t, size_t> preparedByHash_;  // content hash -> prepared blob
  std::unordered_map<std::string, size_t> preparedByKey_;     // ops::PreparedBlob::key -> blob
  std::map<int, size_t> constantBlob_;                        // graph tensor -> blob
  std::vector<std::vector<size_t>> preparedBlob_;             // node, prepared index -> blob
  uint64_t bytes_ = 0;
  std::vector<uint64_t> segmentBytes_;
  std::vector<vk::OwnedAllocation> memory_;  // one per segment
};

}  // namespace cogstereo::graph
