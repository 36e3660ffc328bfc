// The pictures' colour maps on known values, the colour bar and the error tile of the panel.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <limits>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "disparity_png/picture.hpp"
#include "test_util.hpp"

using namespace cogstereo;

namespace {

using Rgb = std::array<unsigned char, 3>;
Rgb rgbAt(const cv::Mat& bgr, int y, int x) {
  const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
  return {c[2], c[1], c[0]};
}
std::string tmpPng(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("cogstereo_colour_" + std::to_string(::getpid()) + name)).string();
}

}  // namespace

TEST_CASE("the colour maps give their published end colours and clamp outside [0, 1]") {
  // Turbo's table (Mikhailov, Google 2019): (0.18995, 0.07176, 0.23217) .. (0.47960, 0.01583, 0.01055).
  CHECK(colourAt(ColourMap::Turbo, 0.0) == Rgb{48, 18, 59});
  CHECK(colourAt(ColourMap::Turbo, 1.0) == Rgb{122, 4, 3});
  // matplotlib's inferno: (0.001462, 0.000466, 0.013866) .. (0.988362, 0.998364, 0.644924).
  CHECK(colourAt(ColourMap::Inferno, 0.0) == Rgb{0, 0, 4});
  CHECK(colourAt(ColourMap::Inferno, 1.0) == Rgb{252, 255, 164});
  CHECK(colourAt(ColourMap::Turbo, -3.0) == colourAt(ColourMap::Turbo, 0.0));
  CHECK(colourAt(ColourMap::Turbo, 7.0) == colourAt(ColourMap::Turbo, 1.0));
  CHECK(colourAt(ColourMap::Inferno, std::nan("")) == colourAt(ColourMap::Inferno, 0.0));
  // Inferno grows brighter all the way (what makes it a magnitude scale).
  int previous = -1;
  for (int i = 0; i <= 255; i += 15) {
    const Rgb c = colourAt(ColourMap::Inferno, i / 255.0);
    const int sum = c[0] + c[1] + c[2];
    CHECK(sum > previous);
    previous = sum;
  }
  CHECK(std::string(colourMapName(ColourMap::Turbo)) == "turbo");
}

TEST_CASE("writeColorPng maps the finite range onto the colour map and draws its bar") {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  HostTensor map({1, 1, 50, 60});
  for (int64_t y = 0; y < 50; ++y)
    for (int64_t x = 0; x < 60; ++x) map.at(0, 0, y, x) = 10.0f + static_cast<float>(x) * 0.5f;  // 10 .. 39.5
  map.at(0, 0, 0, 0) = nan;
  map.at(0, 0, 1, 0) = inf;  // neither stretches the range
  const std::string path = tmpPng("ramp.png");
  writeColorPng(path, map, ColourMap::Turbo, "px");
  const cv::Mat png = cv::imread(path);
  REQUIRE(!png.empty());
  const int top = png.rows - 50;  // the strip above the map holds the bar's label
  CHECK(top > 0);
  CHECK(png.cols > 60 + 16);
  CHECK(rgbAt(png, top + 5, 0) == colourAt(ColourMap::Turbo, 0.0));   // 10, the minimum
  CHECK(rgbAt(png, top + 5, 59) == colourAt(ColourMap::Turbo, 1.0));  // 39.5, the maximum
  CHECK(rgbAt(png, top + 5, 30) == colourAt(ColourMap::Turbo, 15.0 / 29.5));
  CHECK(rgbAt(png, top + 0, 0) == Rgb{0, 0, 0});  // NaN and infinity are black
  CHECK(rgbAt(png, top + 1, 0) == Rgb{0, 0, 0});
  const int barX = 60 + 6 + 8;  // the bar's middle column: top = the maximum, bottom = the minimum
  CHECK(rgbAt(png, top, barX) == colourAt(ColourMap::Turbo, 1.0));
  CHECK(rgbAt(png, png.rows - 1, barX) == colourAt(ColourMap::Turbo, 0.0));
  std::filesystem::remove(path);

  const picture::ValueRange range = picture::finiteRange(map);
  CHECK(range.lo == 10.0);
  CHECK(range.hi == 39.5);
  CHECK(picture::formatValue(24.75, range) == "24.8");
  CHECK(picture::formatValue(0.1234, {0.0, 0.5}) == "0.123");
  CHECK(picture::formatValue(251.4, {0.0, 300.0}) == "251");
}

TEST_CASE("the panel's error tile marks bad pixels red and pixels without ground truth black") {
  HostTensor gt({1, 1, 1, 5}), disparity({1, 1, 1, 5});
  gt.data = {10.0f, 10.0f, 10.0f, std::numeric_limits<float>::infinity(), 10.0f};
  disparity.data = {10.0f, 11.0f, 12.5f, 3.0f, std::numeric_limits<float>::quiet_NaN()};
  cv::Mat error;
  CHECK(picture::errorImage(disparity, gt, 2.0, error) == doctest::Approx(50.0));  // 2 bad of 4 with truth
  CHECK(rgbAt(error, 0, 0) == Rgb{245, 245, 245});                                 // exact: white
  CHECK(rgbAt(error, 0, 1) == Rgb{163, 163, 163});  // 1 px of 2: halfway to the dark grey (80)
  CHECK(rgbAt(error, 0, 2) == Rgb{230, 0, 0});      // 2.5 px: bad-2
  CHECK(rgbAt(error, 0, 3) == Rgb{0, 0, 0});        // no ground truth
  CHECK(rgbAt(error, 0, 4) == Rgb{230, 0, 0});      // no disparity where there is truth: bad
}

TEST_CASE("writeStereoPanel lays out four tiles and refuses maps of another size") {
  const int h = 40, w = 64;
  StereoPanel panel{Image8{h, w, std::vector<unsigned char>(h * w * 3, 90)}, HostTensor({1, 1, h, w}, 5.0f),
                    HostTensor({1, 1, h, w}, 6.0f), HostTensor({1, 1, h, w}, 1.0f), "a test"};
  panel.disparity.data[0] = 9.0f;
  const std::string path = tmpPng("panel.png");
  writeStereoPanel(path, panel);
  const cv::Mat png = cv::imread(path);
  REQUIRE(!png.empty());
  CHECK(png.cols > 2 * w);
  CHECK(png.rows > 2 * h);
  std::filesystem::remove(path);

  panel.groundTruth = HostTensor({1, 1, h, w - 1}, 6.0f);
  CHECK_THROWS_WITH(writeStereoPanel(path, panel),
                    doctest::Contains("the ground truth is 63x40 but the disparity 64x40"));
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_THROWS_WITH(writeColorPng("/no/such/dir/x.png", HostTensor({1, 1, 2, 2}, 1.0f)),
                    "cannot write '/no/such/dir/x.png'");
  CHECK_THROWS_WITH(writeColorPng(path, HostTensor({1, 2, 2, 2}, 1.0f)),
                    doctest::Contains("expected a 1x1xHxW map, got"));
}
