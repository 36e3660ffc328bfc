#pragma once
// A Middlebury-layout scene for the eval tests: a shifted gradient pair, ground truth 3 px with
// the first row invalid, and a mask whose four left columns are occluded.
#include <opencv2/imgcodecs.hpp>

#include <limits>

#include "cli_util.hpp"
#include "cogstereo/io.hpp"

namespace clitest {

inline void writeMiddleburyScene(const fs::path& dir, int w, int h, int shift) {
  fs::create_directories(dir);
  fs::copy_file(writePpm(w, h, "l.ppm", shift), dir / "im0.png",
                fs::copy_options::overwrite_existing);  // read by content
  fs::copy_file(writePpm(w, h, "r.ppm", shift + 3), dir / "im1.png", fs::copy_options::overwrite_existing);
  HostTensor gt(Shape{1, 1, h, w}, 3.0f);
  for (int x = 0; x < w; ++x) gt.at(0, 0, 0, x) = std::numeric_limits<float>::infinity();
  writePfm((dir / "disp0GT.pfm").string(), gt);
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(255));
  mask.colRange(0, 4).setTo(128);
  if (!cv::imwrite((dir / "mask0nocc.png").string(), mask))
    throw std::runtime_error("cannot write " + (dir / "mask0nocc.png").string());
}

}  // namespace clitest
