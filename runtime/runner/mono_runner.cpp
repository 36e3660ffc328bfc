// MonoRunner: Depth-Anything-V2 compiled per image size on first use.
#include "cogstereo/dav2.hpp"
#include "cogstereo/runner.hpp"
#include "cogstereo/weights.hpp"
#include "runner/compiled_sizes.hpp"
#include "runner/runner_checks.hpp"

namespace cogstereo {

MonoRunner::MonoRunner(const std::string& weightsPath, const RunnerOptions& options)
    : ownContext_(detail::checkedContext(options)), context_(ownContext_.get()) {
  open(weightsPath, options);
}

MonoRunner::MonoRunner(Context& context, const std::string& weightsPath, const RunnerOptions& options)
    : context_(&context) {
  checkRunnerOptions(options);
  open(weightsPath, options);
}

void MonoRunner::open(const std::string& weightsPath, const RunnerOptions& options) {
  weightsPath_ = weightsPath;
  options_ = options;
  name_ = Dav2Config::fromWeights(WeightStore(weightsPath)).name;  // an Error now for a wrong file
  compiled_ = std::make_unique<detail::CompiledSizes<DepthAnythingV2>>(options.maxCompiledSizes);
}

// Members go in reverse order: the compiled models' device memory before the Context.
MonoRunner::~MonoRunner() = default;

DepthAnythingV2& MonoRunner::compiled(int height, int width) {
  return compiled_->get(height, width, [&] {
    CompileOptions compile;
    compile.precision = options_.precision;
    compile.fp16Arithmetic = options_.fp16Arithmetic;
    return std::make_unique<DepthAnythingV2>(*context_, weightsPath_, height, width, options_.dav2InputSize, compile);
  });
}

void MonoRunner::prepare(int height, int width) {
  std::lock_guard lock(mutex_);
  compiled(height, width);
}

HostTensor MonoRunner::run(const Image8& image) {
  detail::checkImage8(image, "the");
  std::lock_guard lock(mutex_);
  return compiled(image.height, image.width).run(image);
}

int MonoRunner::compiledSizes() const {
  std::lock_guard lock(mutex_);
  return compiled_->size();
}

}  // namespace cogstereo
