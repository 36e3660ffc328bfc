// StereoRunner: the network a weights file holds, compiled per image size on first use.
#include <variant>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "cogstereo/runner.hpp"
#include "cogstereo/weights.hpp"
#include "runner/compiled_sizes.hpp"
#include "runner/runner_checks.hpp"

namespace cogstereo {

namespace detail {

class StereoNet {
 public:
  explicit StereoNet(std::unique_ptr<IgevStereo> igev) : net_(std::move(igev)) {}
  explicit StereoNet(std::unique_ptr<RaftStereo> raft) : net_(std::move(raft)) {}
  explicit StereoNet(std::unique_ptr<CogStereo> cog) : net_(std::move(cog)) {}
  StereoResult run(const Image8& left, const Image8& right, const StereoRunner::Progress& progress) {
    // IGEV (and Selective-IGEV) and RAFT-Stereo estimate no uncertainty.
    if (auto* igev = std::get_if<std::unique_ptr<IgevStereo>>(&net_))
      return {(*igev)->run(left, right, progress), std::nullopt};
    if (auto* raft = std::get_if<std::unique_ptr<RaftStereo>>(&net_))
      return {(*raft)->run(left, right, progress), std::nullopt};
    CogStereo::Result r = std::get<std::unique_ptr<CogStereo>>(net_)->run(left, right, progress);
    return {std::move(r.disparity), std::move(r.uncertainty)};
  }

 private:
  std::variant<std::unique_ptr<IgevStereo>, std::unique_ptr<RaftStereo>, std::unique_ptr<CogStereo>> net_;
};

}  // namespace detail

StereoRunner::StereoRunner(const std::string& weightsPath, const RunnerOptions& options)
    : ownContext_(detail::checkedContext(options)), context_(ownContext_.get()) {
  open(weightsPath, options);
}

StereoRunner::StereoRunner(Context& context, const std::string& weightsPath, const RunnerOptions& options)
    : context_(&context) {
  checkRunnerOptions(options);
  open(weightsPath, options);
}

void StereoRunner::open(const std::string& weightsPath, const RunnerOptions& options) {
  weightsPath_ = weightsPath;
  options_ = options;
  // Read the configuration now, so that a wrong or damaged file fails here and not at the
  // first image.
  const WeightStore weights(weightsPath);
  family_ = weights.metadataValue("family");
  detail::checkStereoFamily(weightsPath, family_);
  if (family_ == "igev" || family_ == "selective-igev")
    name_ = IgevConfig::fromWeights(weights).name;
  else if (family_ == "raft-stereo")
    name_ = RaftStereoConfig::fromWeights(weights).name;
  else
    name_ = CogStereoConfig::fromWeights(weights).name;
  compiled_ = std::make_unique<detail::CompiledSizes<detail::StereoNet>>(options.maxCompiledSizes);
}

// Members go in reverse order: the compiled models' device memory before the Context.
StereoRunner::~StereoRunner() = default;

detail::StereoNet& StereoRunner::compiled(int height, int width) {
  return compiled_->get(height, width, [&] {
    CompileOptions compile;
    compile.precision = options_.precision;
    compile.fp16Arithmetic = options_.fp16Arithmetic;
    if (family_ == "igev" || family_ == "selective-igev")
      return std::make_unique<detail::StereoNet>(
          std::make_unique<IgevStereo>(*context_, weightsPath_, height, width, options_.iterations, compile));
    if (family_ == "raft-stereo")
      return std::make_unique<detail::StereoNet>(
          std::make_unique<RaftStereo>(*context_, weightsPath_, height, width, options_.iterations, compile));
    return std::make_unique<detail::StereoNet>(std::make_unique<CogStereo>(
        *context_, weightsPath_, height, width, options_.iterations, options_.dav2InputSize, compile));
  });
}

void StereoRunner::prepare(int height, int width) {
  std::lock_guard lock(mutex_);
  compiled(height, width);
}

StereoResult StereoRunner::run(const Image8& left, const Image8& right, const Progress& progress) {
  detail::checkImage8(left, "left");
  detail::checkImage8(right, "right");
  checkStereoPair(left, right);
  std::lock_guard lock(mutex_);
  return compiled(left.height, left.width).run(left, right, progress);
}

int StereoRunner::compiledSizes() const {
  std::lock_guard lock(mutex_);
  return compiled_->size();
}

}  // namespace cogstereo
