// Hostile and damaged inputs through the command, as a user would meet them: each ends with exit
// status 1 and a message naming the file and what is wrong, never an abort or a result computed
// from a damaged file. The README's "Bad input" table lists these classes.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <fstream>

#include "cli_util.hpp"
#include "test_util.hpp"

using namespace clitest;

namespace {

using Bytes = std::vector<unsigned char>;

fs::path writeBytes(const std::string& name, const Bytes& bytes) {
  const fs::path p = tmp(name);
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return p;
}
fs::path writeText(const std::string& name, const std::string& text) {
  return writeBytes(name, Bytes(text.begin(), text.end()));
}

Bytes encoded(const std::string& ext, const cv::Mat& m) {
  Bytes b;
  REQUIRE(cv::imencode(ext, m, b));
  return b;
}

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
  }
  return ~c;
}
void put32(Bytes& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (24 - 8 * i));
}
// A valid PNG whose IHDR declares another size, its CRC recomputed so only the size is wrong.
Bytes pngDeclaring(const cv::Mat& m, uint32_t w, uint32_t h) {
  Bytes b = encoded(".png", m);
  put32(b, 16, w);
  put32(b, 20, h);
  put32(b, 29, crc32(&b[12], 17));
  return b;
}
Bytes bmpDeclaring(const cv::Mat& m, int32_t w, int32_t h) {
  Bytes b = encoded(".bmp", m);
  std::memcpy(&b[18], &w, 4);
  std::memcpy(&b[22], &h, 4);
  return b;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("hostile images, maps, masks and calibration files end in exit 1 and a message naming them") {
  cv::Mat image(48, 80, CV_8UC3);
  cv::randu(image, 0, 255);
  const fs::path good = writeBytes("hostile_good.png", encoded(".png", image));
  Bytes cutPng = encoded(".png", image), flippedPng = cutPng, cutJpeg = encoded(".jpg", image);
  cutPng.resize(cutPng.size() / 2);
  flippedPng[flippedPng.size() / 2] ^= 0x10;
  cutJpeg.resize(cutJpeg.size() / 2);
  Bytes hugeTable = encoded(".jpg", image);  // the first Huffman table's last count raised to 255
  for (size_t i = 2; i + 20 < hugeTable.size(); ++i)
    if (hugeTable[i] == 0xff && hugeTable[i + 1] == 0xc4) {
      hugeTable[i + 4 + 16] = 255;
      break;
    }
  std::string pfmNan = "Pf\n80 48\n-1\n";
  for (int i = 0; i < 80 * 48; ++i) pfmNan.append("\x00\x00\xc0\x7f", 4);  // quiet NaN

  struct Case {
    std::string what, file, message;
  };
  const std::vector<Case> images = {
      {"PNG declaring 100000x100000", writeBytes("h1.png", pngDeclaring(image, 100000, 100000)), "too large"},
      {"PNG declaring 0x48", writeBytes("h2.png", pngDeclaring(image, 0, 48)), "0-pixel image"},
      {"PNG cut in half", writeBytes("h3.png", cutPng), "damaged PNG: "},
      {"PNG with a flipped bit", writeBytes("h4.png", flippedPng), "fails its CRC"},
      {"JPEG cut in half", writeBytes("h5.jpg", cutJpeg), "damaged"},
      {"JPEG with a Huffman table of over 256 codes", writeBytes("h5b.jpg", hugeTable), "a table has at most 256"},
      {"BMP declaring 0 columns", writeBytes("h6.bmp", bmpDeclaring(image, 0, 48)), "declares 0x48 pixels"},
      {"BMP declaring 100000x100000", writeBytes("h7.bmp", bmpDeclaring(image, 100000, 100000)), "too large"},
      {"PPM declaring 100000x100000", writeText("h8.ppm", "P6\n100000 100000\n255\nxyz"), "is truncated"},
      {"PPM of 0x0", writeText("h9.ppm", "P6\n0 0\n255\n"), "the size is 0x0"},
      {"PFM declaring 100000x100000", writeText("h10.pfm", "Pf\n100000 100000\n-1\nxyz"), "is truncated: expected"},
      {"PFM of width -5", writeText("h11.pfm", "Pf\n-5 10\n-1\n"), "the size is -5x10"},
      {"PFM of width 10^20", writeText("h12.pfm", "Pf\n99999999999999999999 10\n-1\n"), "is not two integers"},
      {"PFM of scale 0", writeText("h13.pfm", "Pf\n4 4\n0\n"), "the scale is not a non-zero number"},
      {"empty file", writeText("h14.png", ""), "the file is empty"},
      {"a directory", fs::temp_directory_path().string(), "it is a directory"},
      {"a TIFF", writeBytes("h15.tif", {'I', 'I', 42, 0, 8, 0, 0, 0}), "TIFF is not supported"},
  };
  const std::string out = tmp("hostile_out.pfm").string();
  for (const Case& c : images) {
    const Run r = cli("stereo --model sgbm --sgbm-disparities 16 --left '" + c.file + "' --right '" + c.file +
                      "' --out '" + out + "'");
    CHECK_MESSAGE(r.code == 1, c.what << ": exit " << r.code << ", " << r.err);
    CHECK_MESSAGE(has(r.err, c.file), c.what << ": " << r.err);
    CHECK_MESSAGE(has(r.err, c.message), c.what << ": " << r.err);
    CHECK_MESSAGE(!has(r.err, "terminate called"), c.what);
  }

  // NaN pixels in a PFM image read as 0, as documented; the run goes on.
  const fs::path nan = writeText("h16.pfm", pfmNan);
  Run r = cli("stereo --model sgbm --sgbm-disparities 16 --left '" + nan.string() + "' --right '" + good.string() +
              "' --out '" + out + "'");
  CHECK_MESSAGE(r.code == 0, r.err);

  // Ground truth and masks (OpenCV's reader throws for declared sizes past its limit).
  const std::vector<Case> truths = {
      {"KITTI PNG declaring 100000x100000",
       writeBytes("g1.png", pngDeclaring(cv::Mat(48, 80, CV_16U, 300), 100000, 100000)), "cannot read KITTI disparity"},
      {"ground-truth PFM cut short", writeText("g2.pfm", "Pf\n80 48\n-1\nabc"), "is truncated"},
  };
  for (const Case& c : truths) {
    r = cli("eval --model sgbm --sgbm-disparities 16 --left '" + good.string() + "' --right '" + good.string() +
            "' --gt '" + c.file + "'");
    CHECK_MESSAGE(r.code == 1, c.what << ": " << r.err);
    CHECK_MESSAGE((has(r.err, c.file) && has(r.err, c.message)), c.what << ": " << r.err);
  }
  const fs::path gt = writeText("g3.pfm", pfmNan);
  const fs::path mask = writeBytes("g4.png", pngDeclaring(cv::Mat(48, 80, CV_8U, 255), 100000, 100000));
  r = cli("eval --model sgbm --sgbm-disparities 16 --left '" + good.string() + "' --right '" + good.string() +
          "' --gt '" + gt.string() + "' --mask '" + mask.string() + "'");
  CHECK(r.code == 1);
  CHECK_MESSAGE(has(r.err, "cannot read mask '" + mask.string() + "'"), r.err);

  // Calibration: numbers out of range or malformed.
  for (const std::string& text : {std::string("cam0=[1e999 0 1; 0 1 1; 0 0 1]\nbaseline=1\n"),
                                  std::string("cam0=[100 0 1; 0 100 1; 0 0 1]\nbaseline=-3\n"),
                                  std::string("cam0=[100 0 nan; 0 100 1; 0 0 1]\nbaseline=3\n")}) {
    const fs::path calib = writeText("c.txt", text);
    r = cli("stereo --model sgbm --sgbm-disparities 16 --left '" + good.string() + "' --right '" + good.string() +
            "' --ply '" + tmp("c.ply").string() + "' --calib '" + calib.string() + "'");
    CHECK_MESSAGE(r.code == 1, text << r.err);
    CHECK_MESSAGE(has(r.err, "calibration '" + calib.string() + "'"), r.err);
  }

  // StereoSGBM on an image no wider than its disparities (OpenCV itself would abort).
  r = cli("stereo --model sgbm --left '" + good.string() + "' --right '" + good.string() + "' --out '" + out +
          "' --sgbm-disparities 80");
  CHECK(r.code == 1);
  CHECK_MESSAGE(has(r.err, "sgbm: the images are 80 pixels wide, expected more than the 80 disparities"), r.err);
  for (const char* f : {"hostile_good.png", "hostile_out.pfm", "c.txt", "c.ply"}) fs::remove(tmp(f));
  for (const Case& c : images)
    if (!fs::is_directory(c.file)) fs::remove(c.file);
  for (const Case& c : truths) fs::remove(c.file);
  for (const fs::path& p : {nan, gt, mask}) fs::remove(p);
}

namespace {
// The bundled model's stereo command on a pair.
std::string bundledStereo(const std::string& left, const std::string& right, const std::string& out) {
  return "stereo --weights '" COGSTEREO_TEST_BUNDLED_WEIGHTS "' --left '" + left + "' --right '" + right + "' --out '" +
         out + "'";
}
}  // namespace

TEST_CASE("device memory exhaustion and a lost or hung device end in exit 1 and the reason") {
  const std::string left = writePpm(96, 64, "device_left.ppm", 2), right = writePpm(96, 64, "device_right.ppm");
  const std::string out = tmp("device_out.pfm").string();
  const std::string pair = bundledStereo(left, right, out);
  struct Case {
    std::string env, message;
  };
  const std::vector<Case> cases = {
      {"COGSTEREO_DEVICE_MEMORY_LIMIT=4M", "limited to 4.0 MiB by the device memory limit"},
      {"COGSTEREO_DEVICE_MEMORY_LIMIT=lots", "COGSTEREO_DEVICE_MEMORY_LIMIT 'lots' is not a size"},
      {"COGSTEREO_SIMULATE_GPU_FAULT=device-lost", "was lost while running the warm-up dispatches"},
      {"COGSTEREO_SIMULATE_GPU_FAULT=timeout@2", "within the GPU timeout of 600 s"},
      {"COGSTEREO_GPU_TIMEOUT=never", "COGSTEREO_GPU_TIMEOUT 'never': expected a positive number of seconds"},
  };
  for (const Case& c : cases) {
    const Run r = cli(pair, c.env);
    CHECK_MESSAGE(r.code == 1, c.env << ": exit " << r.code << ", " << r.err);
    CHECK_MESSAGE(has(r.err, "cogstereo stereo: "), c.env << ": " << r.err);
    CHECK_MESSAGE(has(r.err, c.message), c.env << ": " << r.err);
    CHECK_MESSAGE(!fs::exists(out), c.env);
  }
  const Run fits = cli(pair, "COGSTEREO_DEVICE_MEMORY_LIMIT=256M COGSTEREO_GPU_TIMEOUT=60");
  CHECK_MESSAGE(fits.code == 0, fits.err);
  CHECK(fs::exists(out));
  for (const std::string& f : {left, right, out}) fs::remove(f);
}

TEST_CASE("under an address-space limit the command ends in out-of-memory errors, never a crash") {
  // 960x640 needs about 2 GB of address space in all (lavapipe's device memory is host memory);
  // each limit runs out at another place: mapping the weights, a host allocation, the device's.
  const std::string left = writePpm(960, 640, "limit_left.ppm", 2), right = writePpm(960, 640, "limit_right.ppm");
  const std::string out = tmp("limit_out.pfm").string();
  const std::string pair = bundledStereo(left, right, out);
  int refused = 0;
  for (const std::string kib : {"600000", "1000000", "1400000"}) {
    // Without the validation layer: how it copes with running out is not what is tested here.
    const Run r = cli(pair, "ulimit -v " + kib + "; COGSTEREO_VALIDATION=0");
    CAPTURE(kib);
    CAPTURE(r.err);
    CHECK((r.code == 0 || r.code == 1));
    if (r.code != 1) continue;
    ++refused;
    CHECK((has(r.err, "out of host memory") || has(r.err, "out of device memory") ||
           has(r.err, "Cannot allocate memory")));
    CHECK(!fs::exists(out));
  }
  CHECK(refused > 0);
  for (const std::string& f : {left, right, out}) fs::remove(f);
}
