// The persistent pipeline cache: written with its header, reused, and ignored when damaged
// or written for another device.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "test_util.hpp"
#include "vk/context_impl.hpp"
#include "vk/pipeline_cache.hpp"

using namespace testutil;
namespace fs = std::filesystem;

namespace {
fs::path freshDir(const char* name) {
  fs::path d = fs::temp_directory_path() / (std::string("cogstereo_cache_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

void compileSomething(Context& ctx) {
  Graph g;
  g.output("y", g.activation(g.input("x", {1, 4, 2, 2}), {Activation::Tanh}));
  Executor exec(ctx, g);
}
}  // namespace

TEST_CASE("the pipeline cache is saved with a device header and loaded next time") {
  const fs::path dir = freshDir("roundtrip");
  ContextOptions o;
  o.pipelineCacheDir = dir.string();
  std::string path;
  {
    Context ctx(o);
    CHECK(!ctx.impl().pipelineCache->loadedFromDisk());
    compileSomething(ctx);
    path = ctx.impl().pipelineCache->path();
  }
  REQUIRE(fs::exists(path));
  const std::string header = cogstereo::vk::pipelineCacheHeader(listDevices()[0], 0, 0);
  CHECK(fs::file_size(path) >= header.size());
  {
    Context ctx(o);
    CHECK(ctx.impl().pipelineCache->loadedFromDisk());
  }
  fs::remove_all(dir);
}

TEST_CASE("a damaged or foreign pipeline cache file is ignored, not trusted") {
  const fs::path dir = freshDir("damaged");
  ContextOptions o;
  o.pipelineCacheDir = dir.string();
  std::string path;
  {
    Context ctx(o);
    compileSomething(ctx);
    path = ctx.impl().pipelineCache->path();
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  REQUIRE(bytes.size() > 12);
  bytes[10] ^= 0x5a;  // inside the vendor/device id: the header no longer matches
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  {
    Context ctx(o);
    CHECK(!ctx.impl().pipelineCache->loadedFromDisk());
    compileSomething(ctx);  // still works, and rewrites a good file on exit
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc).write("short", 5);
  {
    Context ctx(o);
    CHECK(!ctx.impl().pipelineCache->loadedFromDisk());
  }
  o.pipelineCacheDir = "none";
  {
    Context ctx(o);
    CHECK(ctx.impl().pipelineCache->path().empty());
  }
  fs::remove_all(dir);
}
