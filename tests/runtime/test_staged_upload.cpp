// Uploads through staging (graph/staged_upload.hpp), the discrete-GPU path of the weight upload:
// many pieces per submission, pieces split across halves, every byte where it was sent.
#include <doctest/doctest.h>

#include <cstring>

#include "graph/staged_upload.hpp"
#include "test_util.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"

using namespace testutil;

TEST_CASE("a staged upload packs many pieces into each submission and splits the larger ones") {
  cogstereo::Context::Impl& ctx = context().impl();
  // The destination is host-visible on every device, so the bytes can be read back anywhere.
  const cogstereo::vk::OwnedAllocation dst(*ctx.allocator, 1 << 20, cogstereo::vk::MemoryUsage::Staging, "test");
  std::memset(dst->mapped, 0, 1 << 20);
  std::vector<unsigned char> sent(1 << 20, 0);
  const cogstereo::vk::CommandPool pool = cogstereo::vk::createCommandPool(ctx.device, ctx.queueFamily);
  size_t total = 0;
  {
    cogstereo::graph::StagedUpload upload(ctx, pool.get(), 8192);  // halves of 4 KiB
    uint32_t seed = 7;
    size_t at = 0;
    // Sizes from 1 byte to three halves, at odd offsets: some share a half, some span several.
    for (size_t size : {1, 3, 100, 4095, 4096, 4097, 12000, 17, 250, 9000, 1, 2048}) {
      std::vector<unsigned char> piece(size);
      for (unsigned char& c : piece) c = static_cast<unsigned char>((seed = seed * 1103515245u + 12345u) >> 16);
      upload.write(piece.data(), size, {dst->buffer, dst->offset + at, size});
      std::memcpy(sent.data() + at, piece.data(), size);
      at += size + 13;
      total += size;
    }
    upload.finish();
    // 35 708 bytes in 4 KiB halves, each half filled before it is sent: 9 submissions for 12
    // pieces, 4 of them split.
    CHECK(total == 35708);
    CHECK(upload.submissions() == 9);
  }
  CHECK(std::memcmp(dst->mapped, sent.data(), sent.size()) == 0);
}
