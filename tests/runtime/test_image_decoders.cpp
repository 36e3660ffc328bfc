// readImage8's decoders (stb_image for PNG, JPEG and BMP, ours for PGM/PPM) against the reader
// they replace: cv::imread(IMREAD_UNCHANGED), 16 bit scaled by 1/257, grey and BGRA made BGR.
// Lossless files must give the same bytes; JPEG is measured; the formats that are refused
// must say which format they are.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"

using namespace cogstereo;
using testutil::errorOf;
namespace fs = std::filesystem;

namespace {

const fs::path kFixtures = fs::path(COGSTEREO_TEST_DATA) / "images";  // weights/tools/make_image_fixtures.py

fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("cogstereo_dec_" + std::to_string(::getpid()) + "_" + name);
}

// What readImage8 returned while it read through OpenCV.
Image8 opencvImage8(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(!m.empty());
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  REQUIRE(m.depth() == CV_8U);
  if (m.channels() == 1)
    cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4)
    cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  REQUIRE(m.channels() == 3);
  Image8 img{m.rows, m.cols, {}};
  for (int y = 0; y < m.rows; ++y) img.bgr.insert(img.bgr.end(), m.ptr(y), m.ptr(y) + m.cols * 3);
  return img;
}

void checkSameAsOpencv(const std::string& path) {
  CAPTURE(path);
  const Image8 ours = readImage8(path), theirs = opencvImage8(path);
  CHECK(ours.width == theirs.width);
  CHECK(ours.height == theirs.height);
  CHECK(ours.bgr == theirs.bgr);
}

cv::Mat randomMat(int h, int w, int depth, int channels) {
  cv::Mat m(h, w, CV_MAKETYPE(depth, channels));
  cv::randu(m, 0, depth == CV_16U ? 65536 : 256);
  return m;
}

void writeBytes(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

}  // namespace

TEST_CASE("PNG, PGM/PPM and BMP files OpenCV writes read as OpenCV reads them, at 8 and 16 bit") {
  cv::theRNG().state = 11;
  struct Format {
    std::string extension;
    std::vector<int> depths, channels;
  };
  const std::vector<Format> formats = {{".png", {CV_8U, CV_16U}, {1, 3, 4}},
                                       {".pgm", {CV_8U, CV_16U}, {1}},
                                       {".ppm", {CV_8U, CV_16U}, {3}},
                                       {".bmp", {CV_8U}, {1, 3}}};
  for (const auto& [h, w] : std::vector<std::pair<int, int>>{{1, 1}, {1, 7}, {6, 1}, {13, 17}, {33, 64}})
    for (const Format& f : formats)
      for (int depth : f.depths)
        for (int channels : f.channels) {
          const fs::path p = tmp("random" + f.extension);
          REQUIRE(cv::imwrite(p.string(), randomMat(h, w, depth, channels)));
          checkSameAsOpencv(p.string());
          fs::remove(p);
        }
}

TEST_CASE("every 16-bit value becomes the 8-bit value OpenCV's convertTo gave") {
  cv::Mat all(256, 256, CV_16UC1);
  for (int i = 0; i < 65536; ++i) all.at<uint16_t>(i / 256, i % 256) = static_cast<uint16_t>(i);
  for (const char* extension : {".png", ".pgm"}) {
    const fs::path p = tmp(std::string("all16") + extension);
    REQUIRE(cv::imwrite(p.string(), all));
    checkSameAsOpencv(p.string());
    fs::remove(p);
  }
}

TEST_CASE(
    "palette, low bit-depth, transparent, grey+alpha, interlaced PNG and 1-32 bit BMP read as OpenCV reads them") {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kFixtures)) {
    if (entry.path().filename().string().starts_with("refused_")) continue;
    checkSameAsOpencv(entry.path().string());
    ++files;
  }
  CHECK(files == 22);
}

TEST_CASE("formats OpenCV read and no decoder here reads are refused by name") {
  const cv::Mat img(4, 5, CV_8UC3, cv::Scalar(1, 2, 3));
  const fs::path tiff = tmp("c.tiff"), pam = tmp("c.pam"), plain = tmp("plain.ppm");
  REQUIRE(cv::imwrite(tiff.string(), img));
  REQUIRE(cv::imwrite(pam.string(), img));
  REQUIRE(cv::imwrite(plain.string(), img, {cv::IMWRITE_PXM_BINARY, 0}));
  const auto refusal = [](const fs::path& p, const std::string& format) {
    return "cannot read image '" + p.string() + "': " + format +
           " is not supported; convert it to PNG (read: PNG, JPEG, BMP, PGM/PPM, PFM)";
  };
  CHECK(errorOf([&] { readImage8(tiff.string()); }) == refusal(tiff, "TIFF"));
  CHECK(errorOf([&] { readImage8(pam.string()); }) == refusal(pam, "PAM (P7)"));
  CHECK(errorOf([&] { readImage8(plain.string()); }) == refusal(plain, "plain-text or 1-bit PBM/PGM/PPM (P1 to P4)"));
  const fs::path plainPgm = kFixtures / "refused_plain.pgm", rle = kFixtures / "refused_rle8.bmp",
                 bmp16 = kFixtures / "refused_bits16.bmp";
  CHECK(errorOf([&] { readImage8(plainPgm.string()); }) ==
        refusal(plainPgm, "plain-text or 1-bit PBM/PGM/PPM (P1 to P4)"));
  CHECK(errorOf([&] { readImage8(rle.string()); }) == refusal(rle, "RLE-compressed BMP"));
  CHECK(errorOf([&] { readImage8(bmp16.string()); }) == refusal(bmp16, "16-bit BMP"));
  bool unsupported = false;
  try {
    readImage8(tiff.string());
  } catch (const Error& e) {
    unsupported = e.kind() == ErrorKind::Unsupported;
  }
  CHECK(unsupported);
  for (const auto& p : {tiff, pam, plain}) fs::remove(p);
}

TEST_CASE("damaged PGM/PPM files and images name the problem") {
  const fs::path p = tmp("bad.pgm");
  const std::string prefix = "cannot read image '" + p.string() + "': ";
  writeBytes(p, "P5\n4 2\n255\n" + std::string(7, 'x'));
  CHECK(errorOf([&] { readImage8(p.string()); }) ==
        prefix + "the 4x2 PGM/PPM is truncated: expected 8 bytes of pixels, found 7");
  writeBytes(p, "P6\n4 2\n300\n" + std::string(47, 'x'));
  CHECK(errorOf([&] { readImage8(p.string()); }) ==
        prefix + "the 4x2 PGM/PPM is truncated: expected 48 bytes of pixels, found 47");
  writeBytes(p, "P5\n4 2\n70000\n");
  CHECK(errorOf([&] { readImage8(p.string()); }) ==
        prefix + "bad PGM/PPM header: maxval is 70000, expected 1 to 65535");
  writeBytes(p, "P5\n4 x\n");
  CHECK(errorOf([&] { readImage8(p.string()); }) == prefix + "bad PGM/PPM header: expected the height, found 'x'");
  writeBytes(p, "P5\n4 ");
  CHECK(errorOf([&] { readImage8(p.string()); }) == prefix + "bad PGM/PPM header: the header ends before the height");
  writeBytes(p, "P5\n4x2 255\n");
  CHECK(errorOf([&] { readImage8(p.string()); }) ==
        prefix + "bad PGM/PPM header: the width is followed by 'x', expected whitespace");
  writeBytes(p, "P5\n0 2 255\n");
  CHECK(errorOf([&] { readImage8(p.string()); }) == prefix + "bad PGM/PPM header: the size is 0x2");
  writeBytes(p, "P5\n1234567 2 255\n");
  CHECK(errorOf([&] { readImage8(p.string()); }) == prefix + "bad PGM/PPM header: the width has more than 6 digits");
  const fs::path png = tmp("cut.png");
  std::vector<unsigned char> encoded;
  REQUIRE(cv::imencode(".png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(9, 8, 7)), encoded));
  writeBytes(png, std::string(encoded.begin(), encoded.begin() + 40));
  CHECK(errorOf([&] { readImage8(png.string()); }) ==
        "cannot read image '" + png.string() +
            "': damaged PNG: it ends at byte 40 without its IEND chunk (truncated?)");
  fs::remove(p);
  fs::remove(png);
}

// stb_image's IDCT and chroma upsampling round differently from libjpeg's. The figures in the
// README (Images) come from this comparison on the Motorcycle image; here a synthetic one keeps
// the bounds checked.
TEST_CASE("JPEG pixels are within 3 levels of OpenCV's, and differ on few values") {
  cv::Mat img(120, 160, CV_8UC3);
  cv::theRNG().state = 5;
  cv::randn(img, cv::Scalar(128, 128, 128), cv::Scalar(40, 40, 40));
  cv::GaussianBlur(img, img, cv::Size(7, 7), 2.0);
  cv::circle(img, cv::Point(80, 60), 30, cv::Scalar(20, 200, 90), -1);
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& m : {img, grey})
    for (int quality : {50, 75, 90, 95, 100}) {
      CAPTURE(quality);
      CAPTURE(m.channels());
      const fs::path p = tmp("q.jpg");
      REQUIRE(cv::imwrite(p.string(), m, {cv::IMWRITE_JPEG_QUALITY, quality}));
      const Image8 ours = readImage8(p.string()), theirs = opencvImage8(p.string());
      REQUIRE(ours.bgr.size() == theirs.bgr.size());
      int worst = 0;
      size_t differing = 0;
      for (size_t i = 0; i < ours.bgr.size(); ++i) {
        const int d = std::abs(ours.bgr[i] - theirs.bgr[i]);
        worst = std::max(worst, d);
        differing += d != 0;
      }
      CHECK(worst <= (m.channels() == 1 ? 1 : 3));
      CHECK(static_cast<double>(differing) / ours.bgr.size() < 0.15);
      fs::remove(p);
    }
}
