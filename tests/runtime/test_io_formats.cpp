// Image inputs of every format and depth, and the disparity outputs (KITTI PNG, PLY, calibration
// files) written and read back.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"

using namespace cogstereo;
using testutil::errorOf;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("cogstereo_io_" + std::to_string(::getpid()) + "_" + name);
}

// A 5x4 colour test pattern, BGR.
cv::Mat pattern8() {
  cv::Mat m(4, 5, CV_8UC3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 50, y * 60, (x * 7 + y * 31) & 255);
  return m;
}

std::vector<unsigned char> bytes(const cv::Mat& bgr8) {
  std::vector<unsigned char> v;
  for (int y = 0; y < bgr8.rows; ++y) v.insert(v.end(), bgr8.ptr(y), bgr8.ptr(y) + bgr8.cols * 3);
  return v;
}

void writeFloatPfm(const fs::path& p, const char* magic, int w, int h, int channels,
                   const std::vector<float>& topFirst) {
  std::ofstream f(p, std::ios::binary);
  f << magic << "\n" << w << " " << h << "\n-1.0\n";
  for (int y = h - 1; y >= 0; --y)
    f.write(reinterpret_cast<const char*>(&topFirst[static_cast<size_t>(y * w * channels)]), w * channels * 4);
}

}  // namespace

TEST_CASE("readImage8 takes PNG, PPM and PGM at 8 and 16 bit, grey or colour, as 8-bit BGR") {
  const cv::Mat colour = pattern8();
  cv::Mat grey(4, 5, CV_8UC1);
  for (int i = 0; i < 20; ++i) grey.data[i] = static_cast<unsigned char>(i * 12);
  cv::Mat colour16, grey16;
  colour.convertTo(colour16, CV_16U, 257.0);  // 16-bit images scale back exactly by 1/257
  grey.convertTo(grey16, CV_16U, 257.0);
  cv::Mat greyAsBgr;
  cv::merge(std::vector<cv::Mat>{grey, grey, grey}, greyAsBgr);
  struct Case {
    std::string name;
    cv::Mat written, expected;
  };
  for (const Case& c :
       {Case{"c8.png", colour, colour}, Case{"c16.png", colour16, colour}, Case{"g8.png", grey, greyAsBgr},
        Case{"g16.png", grey16, greyAsBgr}, Case{"c8.ppm", colour, colour}, Case{"c16.ppm", colour16, colour},
        Case{"g8.pgm", grey, greyAsBgr}, Case{"g16.pgm", grey16, greyAsBgr}}) {
    CAPTURE(c.name);
    const fs::path p = tmp(c.name);
    REQUIRE(cv::imwrite(p.string(), c.written));
    const Image8 img = readImage8(p.string());
    CHECK(img.width == 5);
    CHECK(img.height == 4);
    CHECK(img.bgr == bytes(c.expected));
    fs::remove(p);
  }
}

TEST_CASE("readImage8 reads JPEG close to what was written") {
  const fs::path p = tmp("c.jpg");
  cv::Mat flat(16, 16, CV_8UC3, cv::Scalar(40, 120, 200));  // flat colour: JPEG keeps it within a step or two
  REQUIRE(cv::imwrite(p.string(), flat));
  const Image8 img = readImage8(p.string());
  REQUIRE(img.bgr.size() == 16u * 16u * 3u);
  for (size_t i = 0; i < img.bgr.size(); i += 3) {
    CHECK(std::abs(img.bgr[i] - 40) <= 3);
    CHECK(std::abs(img.bgr[i + 1] - 120) <= 3);
    CHECK(std::abs(img.bgr[i + 2] - 200) <= 3);
  }
  fs::remove(p);
}

TEST_CASE("readImage8 reads PFM images as floats clamped to 0..255 and rounded") {
  const fs::path grey = tmp("g.pfm"), colour = tmp("c.pfm");
  writeFloatPfm(grey, "Pf", 3, 2, 1, {-5.0f, 0.4f, 127.5f, 254.6f, 300.0f, std::numeric_limits<float>::quiet_NaN()});
  Image8 img = readImage8(grey.string());
  CHECK(img.width == 3);
  CHECK(img.height == 2);
  CHECK(img.bgr == std::vector<unsigned char>{0, 0, 0, 0, 0, 0, 128, 128, 128, 255, 255, 255, 255, 255, 255, 0, 0, 0});
  // PF holds RGB; the image is BGR.
  writeFloatPfm(colour, "PF", 2, 1, 3, {10.0f, 20.0f, 30.0f, 1.0f, 2.0f, 3.0f});
  img = readImage8(colour.string());
  CHECK(img.bgr == std::vector<unsigned char>{30, 20, 10, 3, 2, 1});
  // A disparity reader rejects a colour PFM.
  CHECK(errorOf([&] { readPfm(colour.string()); }).find("is a colour PFM") != std::string::npos);
  fs::remove(grey);
  fs::remove(colour);
}

TEST_CASE("readImage8 errors name the file and the problem") {
  const fs::path empty = tmp("empty.png"), text = tmp("text.png"), dir = tmp("dir.png");
  std::ofstream(empty).close();
  std::ofstream(text) << "not an image at all";
  fs::create_directory(dir);
  CHECK(errorOf([] { readImage8("/no/such.png"); }) == "cannot read image '/no/such.png': no such file");
  CHECK(errorOf([&] { readImage8(empty.string()); }) ==
        "cannot read image '" + empty.string() + "': the file is empty");
  CHECK(errorOf([&] { readImage8(dir.string()); }) == "cannot read image '" + dir.string() + "': it is a directory");
  CHECK(errorOf([&] {
          readImage8(text.string());
        }).find("cannot read image '" + text.string() + "': not an image in a supported format") == 0);
  fs::remove(empty);
  fs::remove(text);
  fs::remove(dir);
}

TEST_CASE("KITTI disparity PNG: d * 256 rounded, 0 for invalid, clamped, and read back") {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const HostTensor d(Shape{1, 1, 2, 4}, {1.0f, 12.3456f, 0.001f, -3.0f, nan, inf, 300.0f, 255.99f});
  const fs::path p = tmp("k.png");
  writeKittiPng(p.string(), d);
  const cv::Mat raw = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  REQUIRE(raw.type() == CV_16UC1);
  const std::vector<uint16_t> expected = {256, 3160, 0, 0, 0, 0, 65535, 65533};  // round(12.3456*256) = 3160
  for (int i = 0; i < 8; ++i) CHECK(raw.at<uint16_t>(i / 4, i % 4) == expected[static_cast<size_t>(i)]);
  const HostTensor back = readKittiPng(p.string());
  CHECK(back.shape == Shape{1, 1, 2, 4});
  for (int i = 0; i < 8; ++i) {
    if (expected[static_cast<size_t>(i)] == 0)
      CHECK(std::isinf(back.data[static_cast<size_t>(i)]));
    else
      CHECK(back.data[static_cast<size_t>(i)] == expected[static_cast<size_t>(i)] / 256.0f);
  }
  const fs::path eight = tmp("k8.png");
  cv::imwrite(eight.string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(3)));
  CHECK(errorOf([&] { readKittiPng(eight.string()); }) ==
        "'" + eight.string() + "' is not a KITTI disparity PNG (expected 16-bit grey, got 1 channel(s) of 8 bit)");
  CHECK(errorOf([&] {
          writeKittiPng(p.string(), HostTensor(Shape{1, 2, 2, 2}));
        }).find("expected a 1x1xHxW disparity, got 1x2x2x2") != std::string::npos);
  fs::remove(p);
  fs::remove(eight);
}

TEST_CASE("Middlebury and KITTI calibration files give focal, principal point, baseline, doffs") {
  const fs::path midd = tmp("calib.txt"), kitti = tmp("calib_cam_to_cam.txt"), frame = tmp("000000.txt"),
                 bad = tmp("bad.txt");
  std::ofstream(midd) << "cam0=[3979.911 0 1244.772; 0 3979.911 1019.507; 0 0 1]\n"
                         "cam1=[3979.911 0 1369.115; 0 3979.911 1019.507; 0 0 1]\ndoffs=124.343\nbaseline=193.001\n"
                         "width=2964\nheight=1988\nndisp=270\n";
  StereoCamera c = readStereoCalib(midd.string());
  CHECK(c.focal == 3979.911);
  CHECK(*c.cx == 1244.772);
  CHECK(*c.cy == 1019.507);
  CHECK(c.doffs == 124.343);
  CHECK(c.baseline == 193.001);
  std::ofstream(kitti) << "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n"
                          "P_rect_02: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 "
                          "1.728540e+02 2.163791e-01 0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n"
                          "P_rect_03: 7.215377e+02 0.000000e+00 6.095593e+02 -3.395242e+02 0.000000e+00 7.215377e+02 "
                          "1.728540e+02 2.199936e+00 0.000000e+00 0.000000e+00 1.000000e+00 2.729905e-03\n";
  c = readStereoCalib(kitti.string());
  CHECK(c.focal == doctest::Approx(721.5377));
  CHECK(*c.cx == doctest::Approx(609.5593));
  CHECK(*c.cy == doctest::Approx(172.854));
  CHECK(c.baseline == doctest::Approx((44.85728 + 339.5242) / 721.5377));
  CHECK(c.doffs == 0.0);
  std::ofstream(frame)
      << "P0: 1 0 2 0 0 1 3 0 0 0 1 0\nP1: 1 0 2 -1 0 1 3 0 0 0 1 0\nP2: 700 0 600 70 0 700 180 0 0 0 1 0\n"
         "P3: 700 0 600 -280 0 700 180 0 0 0 1 0\n";
  c = readStereoCalib(frame.string());
  CHECK(c.focal == 700.0);
  CHECK(c.baseline == doctest::Approx(0.5));
  std::ofstream(bad) << "cam0=[1 0 2; 0 1 3]\nbaseline=1\n";
  CHECK(errorOf([&] { readStereoCalib(bad.string()); }).find("cam0 must hold 9 numbers") != std::string::npos);
  std::ofstream(bad) << "hello=1\n";
  CHECK(errorOf([&] { readStereoCalib(bad.string()); }).find("is neither Middlebury's calib.txt") != std::string::npos);
  std::ofstream(bad) << "cam0=[0 0 1; 0 0 1; 0 0 1]\nbaseline=1\n";
  CHECK(errorOf([&] { readStereoCalib(bad.string()); }).find("the focal length must be a positive number") !=
        std::string::npos);
  CHECK(errorOf([] { readStereoCalib("/no/calib.txt"); }).find("cannot read calibration '/no/calib.txt'") !=
        std::string::npos);
  for (const auto& p : {midd, kitti, frame, bad}) fs::remove(p);
}

TEST_CASE("writePly writes binary little-endian points by the pinhole model, skipping invalid disparities") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const HostTensor d(Shape{1, 1, 2, 3}, {10.0f, 0.0f, 20.0f, nan, -1.0f, 5.0f});
  Image8 left{2, 3, {}};
  for (int i = 0; i < 18; ++i) left.bgr.push_back(static_cast<unsigned char>(i * 10));
  StereoCamera cam;
  cam.focal = 100.0;
  cam.baseline = 0.5;
  cam.cx = 1.0;
  cam.cy = 0.5;
  cam.doffs = 10.0;
  const fs::path p = tmp("cloud.ply");
  CHECK(writePly(p.string(), d, left, cam) == 3);
  std::ifstream f(p, std::ios::binary);
  std::string header, line;
  while (std::getline(f, line) && line != "end_header") header += line + "\n";
  CHECK(header.find("format binary_little_endian 1.0\n") != std::string::npos);
  CHECK(header.find("element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n") != std::string::npos);
  struct Point {
    float x, y, z;
    unsigned char rgb[3];
  };
  // (x, y, d): (0, 0, 10), (2, 0, 20), (2, 1, 5); Z = 100 * 0.5 / (d + 10).
  const std::vector<std::array<double, 4>> expected = {{0, 0, 10, 0}, {2, 0, 20, 2}, {2, 1, 5, 5}};
  for (const auto& e : expected) {
    char raw[15];
    REQUIRE(f.read(raw, 15));
    Point pt;
    std::memcpy(&pt, raw, 12);
    std::memcpy(pt.rgb, raw + 12, 3);
    const double z = 50.0 / (e[2] + 10.0);
    CHECK(pt.z == doctest::Approx(z));
    CHECK(pt.x == doctest::Approx((e[0] - 1.0) * z / 100.0));
    CHECK(pt.y == doctest::Approx((e[1] - 0.5) * z / 100.0));
    const size_t px = static_cast<size_t>(e[3]) * 3;  // BGR in the image, RGB in the file
    CHECK(pt.rgb[0] == left.bgr[px + 2]);
    CHECK(pt.rgb[1] == left.bgr[px + 1]);
    CHECK(pt.rgb[2] == left.bgr[px]);
  }
  CHECK(f.peek() == EOF);
  cam.baseline = 0.0;
  CHECK(errorOf([&] { writePly(p.string(), d, left, cam); }).find("the baseline must be positive, got 0") !=
        std::string::npos);
  cam.baseline = 1.0;
  CHECK(errorOf([&] {
          writePly(p.string(), d, Image8{3, 3, std::vector<unsigned char>(27)}, cam);
        }).find("the image is 3x3 but the disparity 3x2") != std::string::npos);
  fs::remove(p);
}
