#pragma once
// The high-level API: "these weights on these images". A runner opens a converted weights file,
// finds the network it holds, and compiles that network for each image size it is given,
// keeping the compiled models for reuse. The models below it (IgevStereo, RaftStereo,
// CogStereo, DepthAnythingV2) are compiled for one size; the runner is what an application usually wants.
//
//   cogstereo::StereoRunner stereo("cogstereo-demo.safetensors");
//   cogstereo::StereoResult r = stereo.run(cogstereo::readImage8("im0.png"), cogstereo::readImage8("im1.png"));
//   // r.disparity {1, 1, H, W} in pixels; r.uncertainty for CogStereo
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo {

struct RunnerOptions {
  ContextOptions context;  // the device, validation, pipeline cache (when the runner makes its Context)
  int iterations = 32;     // stereo: GRU refinement iterations
  Precision precision = Precision::FP32;
  std::optional<bool> fp16Arithmetic;  // CompileOptions::fp16Arithmetic (unset: on GPUs with shaderFloat16)
  int64_t dav2InputSize = 518;  // the short side Depth-Anything-V2 sees (a multiple of 14): Mono, CogStereo's prior
  // Image sizes kept compiled at once; a new size past this evicts the least recently used one
  // (each holds its own device memory).
  int maxCompiledSizes = 2;
};

// An Error(InvalidArgument) naming the option unless each is in range; the runners' constructors
// call it before they open anything.
void checkRunnerOptions(const RunnerOptions& options);

struct StereoResult {
  HostTensor disparity;                   // {1, 1, H, W}, left-image disparity in full-resolution pixels
  std::optional<HostTensor> uncertainty;  // {1, 1, H, W}, log variance, for networks that estimate one (CogStereo)
};

class DepthAnythingV2;
namespace detail {
class StereoNet;  // IGEV-Stereo, RAFT-Stereo or CogStereo compiled for one size
template <class Model>
class CompiledSizes;
}  // namespace detail

// IGEV-Stereo, Selective-IGEV, RAFT-Stereo or CogStereo of any size, whichever the file holds. run() takes the two
// images of a rectified pair, of one size (at least 32 x 32), and may be called from several threads: calls run one at
// a time.
class StereoRunner {
 public:
  // Makes its own Context from options.context.
  explicit StereoRunner(const std::string& weightsPath, const RunnerOptions& options = {});
  // Runs on the caller's Context, which must outlive the runner.
  StereoRunner(Context& context, const std::string& weightsPath, const RunnerOptions& options = {});
  ~StereoRunner();
  StereoRunner(const StereoRunner&) = delete;
  StereoRunner& operator=(const StereoRunner&) = delete;

  using Progress = std::function<void(int done, int total)>;  // after each GRU iteration
  StereoResult run(const Image8& left, const Image8& right, const Progress& progress = {});
  // Compiles for images of height x width now (run() would at its first image of that size).
  void prepare(int height, int width);

  const std::string& family() const { return family_; }  // "igev" or "cogstereo"
  const std::string& name() const { return name_; }      // the config's name, e.g. "cogstereo-demo"
  bool hasUncertainty() const { return family_ == "cogstereo"; }
  int iterations() const { return options_.iterations; }
  const DeviceInfo& device() const { return context_->device(); }
  int compiledSizes() const;  // how many image sizes are compiled now

 private:
  void open(const std::string& weightsPath, const RunnerOptions& options);
  detail::StereoNet& compiled(int height, int width);  // with mutex_ held

  std::unique_ptr<Context> ownContext_;  // declared first: destroyed last
  Context* context_;
  std::string weightsPath_, family_, name_;
  RunnerOptions options_;
  std::unique_ptr<detail::CompiledSizes<detail::StereoNet>> compiled_;
  mutable std::mutex mutex_;
};

// Depth-Anything-V2 ViT-S/B/L: relative inverse depth (larger = nearer) at the image's size.
class MonoRunner {
 public:
  explicit MonoRunner(const std::string& weightsPath, const RunnerOptions& options = {});
  MonoRunner(Context& context, const std::string& weightsPath, const RunnerOptions& options = {});
  ~MonoRunner();
  MonoRunner(const MonoRunner&) = delete;
  MonoRunner& operator=(const MonoRunner&) = delete;

  HostTensor run(const Image8& image);  // {1, 1, H, W}
  void prepare(int height, int width);  // compiles for that size now

  const std::string& name() const { return name_; }  // e.g. "dav2-vits"
  const DeviceInfo& device() const { return context_->device(); }
  int compiledSizes() const;

 private:
  void open(const std::string& weightsPath, const RunnerOptions& options);
  DepthAnythingV2& compiled(int height, int width);  // with mutex_ held

  std::unique_ptr<Context> ownContext_;  // declared first: destroyed last
  Context* context_;
  std::string weightsPath_, name_;
  RunnerOptions options_;
  std::unique_ptr<detail::CompiledSizes<DepthAnythingV2>> compiled_;
  mutable std::mutex mutex_;
};

}  // namespace cogstereo
