// CogStereo: the compiled CogStereo graph for one image size, with IGEV's and DAv2's input
// preprocessing on the host.
#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/error.hpp"
#include "models/dav2_host.hpp"

namespace cogstereo {

CogStereo::CogStereo(Context& context, const std::string& weightsPath, int64_t height, int64_t width, int iterations,
                     int64_t dav2InputSize, const CompileOptions& options)
    : height_(height), width_(width), dav2InputSize_(dav2InputSize), iterations_(iterations) {
  if (dav2InputSize < 14 || dav2InputSize % 14)
    throw Error(ErrorKind::InvalidArgument, "DAv2 input size " + std::to_string(dav2InputSize) +
                                                " must be a positive multiple of 14 (the patch size)");
  const WeightStore weights(weightsPath);
  cfg_ = CogStereoConfig::fromWeights(weights);
  const auto [dh, dw] = models::dav2NetworkSize(height, width, dav2InputSize);
  const Graph g = buildCogStereoGraph(weights, cfg_, height, width, dh, dw, {.iterations = iterations});
  exec_ = std::make_unique<Executor>(context, g, options);
}

CogStereo::Result CogStereo::run(const Image8& left, const Image8& right, const Progress& progress) {
  checkStereoPair(left, right);
  if (left.height != height_ || left.width != width_)
    throw Error(ErrorKind::InvalidArgument, "images are " + std::to_string(left.width) + "x" +
                                                std::to_string(left.height) + " but the model was built for " +
                                                std::to_string(width_) + "x" + std::to_string(height_));
  Executor::ProgressFn report;
  if (progress)
    report = [&](const std::string& label, size_t, size_t) {
      if (label.rfind("iteration ", 0) == 0) progress(std::stoi(label.substr(10)), iterations_);
    };
  auto out = exec_->run({{"left", igevNormalize(left)},
                         {"right", igevNormalize(right)},
                         {"dav2", models::dav2Preprocess(left, dav2InputSize_)}},
                        report);
  return {std::move(out.at("disparity")), std::move(out.at("uncertainty"))};
}

}  // namespace cogstereo
