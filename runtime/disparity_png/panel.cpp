// The stereo panel: left image, disparity, its error against the ground truth and the
// uncertainty, in a 2 x 2 grid of titled tiles, each at most kTileWidth pixels wide.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "disparity_png/picture.hpp"

namespace cogstereo {

namespace {

constexpr int kTileWidth = 480;

cv::Mat scaledToTile(const cv::Mat& image) {
  if (image.cols <= kTileWidth) return image;
  cv::Mat out;
  const double f = double(kTileWidth) / image.cols;
  cv::resize(image, out, {kTileWidth, std::max(1, int(std::lround(image.rows * f)))}, 0, 0, cv::INTER_AREA);
  return out;
}

// The tiles on a white grid, two to a row, each cell the size of the largest tile.
cv::Mat grid(const std::vector<cv::Mat>& tiles) {
  int cw = 0, ch = 0;
  for (const cv::Mat& t : tiles) {
    cw = std::max(cw, t.cols);
    ch = std::max(ch, t.rows);
  }
  constexpr int gap = 8;
  const int rows = static_cast<int>((tiles.size() + 1) / 2);
  cv::Mat out(rows * ch + (rows + 1) * gap, 2 * cw + 3 * gap, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int x = gap + static_cast<int>(i % 2) * (cw + gap), y = gap + static_cast<int>(i / 2) * (ch + gap);
    tiles[i].copyTo(out(cv::Rect(x, y, tiles[i].cols, tiles[i].rows)));
  }
  return out;
}

}  // namespace

void writeStereoPanel(const std::string& path, const StereoPanel& panel) {
  const std::string what = "cannot write the panel '" + path + "'";
  picture::checkMap(panel.disparity, what + ", disparity");
  picture::checkMap(panel.groundTruth, what + ", ground truth");
  const int64_t h = panel.disparity.shape.h, w = panel.disparity.shape.w;
  auto sameSize = [&](const Shape& s, const std::string& name) {
    if (s.h != h || s.w != w)
      throw Error(ErrorKind::InvalidArgument, what + ": the " + name + " is " + std::to_string(s.w) + "x" +
                                                  std::to_string(s.h) + " but the disparity " + std::to_string(w) +
                                                  "x" + std::to_string(h));
  };
  sameSize(panel.groundTruth.shape, "ground truth");
  sameSize({1, 3, panel.left.height, panel.left.width}, "left image");
  if (panel.left.bgr.size() != static_cast<size_t>(h * w * 3))
    throw Error(ErrorKind::InvalidArgument,
                what + ": the left image holds " + std::to_string(panel.left.bgr.size()) + " bytes, not 3 per pixel");
  if (panel.uncertainty) {
    picture::checkMap(*panel.uncertainty, what + ", uncertainty");
    sameSize(panel.uncertainty->shape, "uncertainty");
  }

  std::vector<cv::Mat> tiles;
  const cv::Mat left(static_cast<int>(h), static_cast<int>(w), CV_8UC3,
                     const_cast<unsigned char*>(panel.left.bgr.data()));
  tiles.push_back(picture::titled(scaledToTile(left), panel.title));

  const picture::ValueRange dr = picture::finiteRange(panel.disparity);
  tiles.push_back(
      picture::titled(picture::withColourBar(scaledToTile(picture::colourise(panel.disparity, ColourMap::Turbo, dr)),
                                             ColourMap::Turbo, dr, "px"),
                      "disparity"));

  cv::Mat error;
  const double badShare = picture::errorImage(panel.disparity, panel.groundTruth, panel.badThreshold, error);
  char title[128];
  std::snprintf(title, sizeof title, "error: white 0 to grey %g px; red bad-%g %.1f %%; black no ground truth",
                panel.badThreshold, panel.badThreshold, badShare);
  tiles.push_back(picture::titled(scaledToTile(error), title));

  if (panel.uncertainty) {
    const picture::ValueRange ur = picture::finiteRange(*panel.uncertainty);
    tiles.push_back(picture::titled(
        picture::withColourBar(scaledToTile(picture::colourise(*panel.uncertainty, ColourMap::Inferno, ur)),
                               ColourMap::Inferno, ur, "log var"),
        "uncertainty"));
  }
  picture::writePng(path, grid(tiles));
}

}  // namespace cogstereo
