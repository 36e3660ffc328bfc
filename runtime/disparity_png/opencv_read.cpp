#include "disparity_png/opencv_read.hpp"

#include <opencv2/imgcodecs.hpp>

#include "cogstereo/error.hpp"

namespace cogstereo {

cv::Mat readUnchanged(const std::string& path, const std::string& what) {
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(ErrorKind::Io, "cannot read " + what + " '" + path + "': " + e.err);
  }
  if (m.empty()) throw Error(ErrorKind::Io, "cannot read " + what + " '" + path + "': missing, unreadable or damaged");
  return m;
}

}  // namespace cogstereo
