// Ground-truth disparities and occlusion masks, as the benchmarks store them.
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"
#include "disparity_png/opencv_read.hpp"

namespace cogstereo {

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  for (size_t i = 0; i < tail.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i]) return false;
  return true;
}

}  // namespace

HostTensor readGroundTruth(const std::string& path) {
  if (endsWith(path, ".png")) return readKittiPng(path);
  if (!endsWith(path, ".pfm"))
    throw Error(ErrorKind::Unsupported, "ground truth '" + path + "': expected a .pfm or a KITTI 16-bit .png");
  HostTensor d = readPfm(path);
  for (float& v : d.data)
    if (!std::isfinite(v)) v = std::numeric_limits<float>::infinity();
  return d;
}

HostTensor readMask(const std::string& path) {
  const cv::Mat m = readUnchanged(path, "mask");
  if (m.depth() != CV_8U || m.channels() != 1)
    throw Error(ErrorKind::InvalidArgument,
                "mask '" + path + "' must be 8-bit grey (0 invalid, 128 occluded, 255 non-occluded)");
  HostTensor mask(Shape{1, 1, m.rows, m.cols});
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const unsigned char v = m.at<unsigned char>(y, x);
      if (v != 0 && v != 128 && v != 255)
        throw Error(ErrorKind::InvalidArgument, "mask '" + path + "' holds " + std::to_string(v) + " at (" +
                                                    std::to_string(x) + ", " + std::to_string(y) +
                                                    "); expected 0, 128 or 255");
      mask.at(0, 0, y, x) = v;
    }
  return mask;
}

GroundTruth loadGroundTruth(const EvalScene& scene) {
  GroundTruth gt{readGroundTruth(scene.groundTruth), std::nullopt};
  auto checkSize = [&](const HostTensor& t, const std::string& path) {
    if (t.shape.h != gt.disparity.shape.h || t.shape.w != gt.disparity.shape.w)
      throw Error(ErrorKind::InvalidArgument, "'" + path + "' is " + std::to_string(t.shape.w) + "x" +
                                                  std::to_string(t.shape.h) + " but the ground truth '" +
                                                  scene.groundTruth + "' is " + std::to_string(gt.disparity.shape.w) +
                                                  "x" + std::to_string(gt.disparity.shape.h));
  };
  if (!scene.mask.empty()) {
    gt.mask = readMask(scene.mask);
    checkSize(*gt.mask, scene.mask);
  } else if (!scene.nonOccludedGt.empty()) {  // KITTI: non-occluded where disp_noc has a value
    const HostTensor noc = readGroundTruth(scene.nonOccludedGt);
    checkSize(noc, scene.nonOccludedGt);
    HostTensor mask(gt.disparity.shape);
    for (size_t i = 0; i < mask.data.size(); ++i)
      mask.data[i] = std::isfinite(noc.data[i])            ? kMaskNonOccluded
                     : std::isfinite(gt.disparity.data[i]) ? kMaskOccluded
                                                           : kMaskInvalid;
    gt.mask = std::move(mask);
  }
  return gt;
}

}  // namespace cogstereo
