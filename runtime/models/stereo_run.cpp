#include "models/stereo_run.hpp"

#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"

namespace cogstereo::models {

HostTensor runStereoGraph(Executor& exec, const Image8& left, const Image8& right, int64_t height, int64_t width,
                          int iterations, const std::function<void(int done, int total)>& progress) {
  auto checkSize = [&](const Image8& image, const char* which) {
    if (image.height != height || image.width != width)
      throw Error(ErrorKind::InvalidArgument, std::string(which) + " image is " + std::to_string(image.width) + "x" +
                                                  std::to_string(image.height) + " but the model was built for " +
                                                  std::to_string(width) + "x" + std::to_string(height));
  };
  checkStereoPair(left, right);
  checkSize(left, "left");
  checkSize(right, "right");
  Executor::ProgressFn report;
  if (progress)
    report = [&](const std::string& label, size_t, size_t) {
      if (label.rfind("iteration ", 0) == 0) progress(std::stoi(label.substr(10)), iterations);
    };
  return exec.run({{"left", igevNormalize(left)}, {"right", igevNormalize(right)}}, report).at("disparity");
}

}  // namespace cogstereo::models
