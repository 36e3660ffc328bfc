#pragma once
// cv::imread for the readers cogstereo_tools keeps on OpenCV (KITTI disparity PNGs, masks), with
// its failures as cogstereo::Error: imread returns an empty image for most damaged files but
// throws cv::Exception for some (a header declaring more pixels than it allows).
#include <opencv2/core.hpp>

#include <string>

namespace cogstereo {

// The file as it is stored (cv::IMREAD_UNCHANGED). Throws Error(Io) "cannot read <what> '<path>':
// <why>" for a missing, unreadable or damaged file.
cv::Mat readUnchanged(const std::string& path, const std::string& what);

}  // namespace cogstereo
