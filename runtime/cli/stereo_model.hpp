#pragma once
// The stereo models the commands can run, behind one interface: the networks (a StereoRunner,
// which compiles once per image size) and OpenCV's StereoSGBM, the classical baseline.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/io.hpp"
#include "cogstereo/runner.hpp"

namespace cogstereo::cli {

class StereoModel {
 public:
  virtual ~StereoModel() = default;
  // Called after each refinement iteration with (done, total).
  using Progress = std::function<void(int done, int total)>;
  virtual StereoResult run(const Image8& left, const Image8& right, const Progress& progress) = 0;
  // Compiles for that image size now, so that run() times inference alone.
  virtual void prepare(int height, int width) = 0;
  virtual std::string name() const = 0;  // from the weights' config, e.g. "igev"
};

// What a --model name can do, known before any weights are loaded.
struct StereoModelKind {
  std::string name;
  bool hasUncertainty = false;
};
// --model's value ("cogstereo", "igev", "raft-stereo", "selective-igev" or "sgbm"; a UsageError otherwise) or, without
// one, the network the weights file holds.
StereoModelKind stereoModelKind(const std::optional<std::string>& name, const std::string& weights);

class Args;
// --weights, --model, --iters, --precision and --sgbm-disparities, for every command that runs a
// stereo network.
void addStereoModelOptions(Args& args);
struct StereoModelChoice {
  StereoModelKind kind;
  std::string weights;
  int iterations = 32;
  Precision precision = Precision::FP32;
  std::optional<bool> fp16Arithmetic;
  int sgbmDisparities = 64;  // --model sgbm only
};
StereoModelChoice stereoModelChoice(const Args& args);

// Images of any size: the networks compile for each new size they are given, keeping the last
// keepSizes compiled (each holds its device memory: one, for a dataset of many sizes).
std::unique_ptr<StereoModel> makeStereoModel(const StereoModelChoice& choice, Context& context, int keepSizes = 1);

}  // namespace cogstereo::cli
