// IgevStereo: the compiled IGEV graph for one image size, with upstream's input normalisation.
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "models/stereo_run.hpp"

namespace cogstereo {

HostTensor igevNormalize(HostTensor rgb255) {
  for (float& v : rgb255.data) v = 2.0f * (v / 255.0f) - 1.0f;  // div, mul, sub: upstream's fp32 order
  return rgb255;
}

HostTensor igevNormalize(const Image8& image) {
  const int64_t h = image.height, w = image.width;
  HostTensor t(Shape{1, 3, h, w});
  for (int64_t c = 0; c < 3; ++c)  // RGB planes from BGR pixels
    for (int64_t y = 0; y < h; ++y)
      for (int64_t x = 0; x < w; ++x) t.at(0, c, y, x) = image.bgr[static_cast<size_t>((y * w + x) * 3 + (2 - c))];
  return igevNormalize(std::move(t));
}

void checkStereoPair(const Image8& left, const Image8& right) {
  if (left.height != right.height || left.width != right.width)
    throw Error(ErrorKind::InvalidArgument, "left image is " + std::to_string(left.width) + "x" +
                                                std::to_string(left.height) + " but right image is " +
                                                std::to_string(right.width) + "x" + std::to_string(right.height) +
                                                "; a stereo pair must have one size");
}

IgevStereo::IgevStereo(Context& context, const std::string& weightsPath, int64_t height, int64_t width, int iterations,
                       const CompileOptions& options)
    : height_(height), width_(width), iterations_(iterations) {
  const WeightStore weights(weightsPath);
  cfg_ = IgevConfig::fromWeights(weights);
  const Graph g = buildIgevGraph(weights, cfg_, height, width, {.iterations = iterations});
  exec_ = std::make_unique<Executor>(context, g, options);
}

HostTensor IgevStereo::run(const Image8& left, const Image8& right, const Progress& progress) {
  return models::runStereoGraph(*exec_, left, right, height_, width_, iterations_, progress);
}

}  // namespace cogstereo
