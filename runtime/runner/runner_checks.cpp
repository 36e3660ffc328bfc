#include "runner/runner_checks.hpp"

#include "cogstereo/error.hpp"

namespace cogstereo {

void checkRunnerOptions(const RunnerOptions& options) {
  auto bad = [](const std::string& what, long long value, const std::string& expected) {
    throw Error(ErrorKind::InvalidArgument,
                "runner option " + what + " is " + std::to_string(value) + "; expected " + expected);
  };
  if (options.iterations < 1 || options.iterations > 1000) bad("iterations", options.iterations, "1 to 1000");
  if (options.maxCompiledSizes < 1) bad("maxCompiledSizes", options.maxCompiledSizes, "at least 1");
  if (options.dav2InputSize < 14 || options.dav2InputSize % 14)
    bad("dav2InputSize", options.dav2InputSize, "a positive multiple of 14 (the patch size)");
}

namespace detail {

std::unique_ptr<Context> checkedContext(const RunnerOptions& options) {
  checkRunnerOptions(options);
  return std::make_unique<Context>(options.context);
}

void checkImage8(const Image8& image, const std::string& which) {
  if (image.height <= 0 || image.width <= 0)
    throw Error(ErrorKind::InvalidArgument, which + " image is " + std::to_string(image.width) + "x" +
                                                std::to_string(image.height) + "; expected a positive size");
  const size_t expected = static_cast<size_t>(image.height) * image.width * 3;
  if (image.bgr.size() != expected)
    throw Error(ErrorKind::InvalidArgument, which + " image holds " + std::to_string(image.bgr.size()) + " bytes; a " +
                                                std::to_string(image.width) + "x" + std::to_string(image.height) +
                                                " image has " + std::to_string(expected) + " (3 per pixel)");
}

void checkStereoFamily(const std::string& weightsPath, const std::string& family) {
  if (family == "cogstereo" || family == "igev" || family == "raft-stereo" || family == "selective-igev") return;
  throw Error(ErrorKind::InvalidArgument,
              "weights '" + weightsPath + "' hold a " + family +
                  " model, not a stereo network (cogstereo, igev, raft-stereo or selective-igev)");
}

}  // namespace detail
}  // namespace cogstereo
