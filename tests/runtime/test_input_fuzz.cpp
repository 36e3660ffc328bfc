// Hostile files through every reader: valid files of each format, mutated by a seeded generator
// (bit flips, overwritten header words, truncation, inserted and repeated bytes, numbers in text
// headers replaced by huge, negative or malformed ones). Each case must either read an image
// whose size matches its data or throw cogstereo::Error; any other exception, a crash or a
// runaway allocation fails the test. 6000 cases in all, about a second.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"

using namespace cogstereo;
namespace fs = std::filesystem;

namespace {

using Bytes = std::vector<unsigned char>;

Bytes encode(const std::string& ext, const cv::Mat& image) {
  Bytes out;
  REQUIRE(cv::imencode(ext, image, out));
  return out;
}

Bytes textBytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

cv::Mat pattern(int h, int w, int type) {
  cv::Mat m(h, w, type);
  cv::randu(m, 0, type == CV_16U ? 65535 : 255);
  return m;
}

Bytes pfmBytes(int h, int w, int channels) {
  std::string header =
      std::string(channels == 3 ? "PF" : "Pf") + "\n" + std::to_string(w) + " " + std::to_string(h) + "\n-1\n";
  Bytes out = textBytes(header);
  for (int i = 0; i < h * w * channels; ++i) {
    const float v = static_cast<float>(i % 97);
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    out.insert(out.end(), p, p + 4);
  }
  return out;
}

// One mutation of a valid file; text headers also get their numbers replaced.
Bytes mutate(Bytes file, std::mt19937& rng) {
  auto pick = [&](size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  const size_t n = file.size();
  switch (pick(7)) {
    case 0:  // flip a few bits
      for (size_t k = 1 + pick(8); k > 0; --k) file[pick(n)] ^= static_cast<unsigned char>(1u << pick(8));
      break;
    case 1: {  // a header word set to an extreme
      const size_t at = pick(std::min<size_t>(n, 64));
      const uint32_t words[] = {0xffffffffu, 0x7fffffffu, 0x80000000u, 0u, 0x00010000u};
      const uint32_t w = words[pick(5)];
      for (size_t i = 0; i < 4 && at + i < n; ++i) file[at + i] = static_cast<unsigned char>(w >> (8 * i));
      break;
    }
    case 2:  // truncated
      file.resize(pick(n));
      break;
    case 3: {  // random bytes inserted
      Bytes junk(1 + pick(32));
      for (auto& b : junk) b = static_cast<unsigned char>(pick(256));
      file.insert(file.begin() + static_cast<std::ptrdiff_t>(pick(n)), junk.begin(), junk.end());
      break;
    }
    case 4: {  // a stretch repeated
      const size_t at = pick(n), len = std::min(n - at, 1 + pick(64));
      Bytes copy(file.begin() + static_cast<std::ptrdiff_t>(at), file.begin() + static_cast<std::ptrdiff_t>(at + len));
      file.insert(file.begin() + static_cast<std::ptrdiff_t>(pick(n)), copy.begin(), copy.end());
      break;
    }
    case 5:  // one byte set to 0, 0xff or anything
      file[pick(n)] = static_cast<unsigned char>(std::array<int, 3>{0, 255, static_cast<int>(pick(256))}[pick(3)]);
      break;
    default: {  // the first number in the first 64 bytes replaced (text headers: PPM, PFM, calib)
      const std::string head(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(std::min<size_t>(n, 64)));
      std::smatch m;
      if (std::regex_search(head, m, std::regex("[0-9][0-9.]*"))) {
        const char* numbers[] = {"0", "-7", "99999999999999999999", "1048577", "100000", "1e309", "nan", "-0", "2.5"};
        const std::string r = numbers[pick(9)];
        file.erase(file.begin() + m.position(), file.begin() + m.position() + m.length());
        file.insert(file.begin() + m.position(), r.begin(), r.end());
      }
    }
  }
  return file;
}

bool wellFormed(const Image8& image) {
  return image.height > 0 && image.width > 0 && image.bgr.size() == size_t(image.height) * image.width * 3;
}
bool wellFormed(const HostTensor& map) {
  return map.shape.n == 1 && map.shape.c == 1 && map.shape.h > 0 && map.shape.w > 0 &&
         int64_t(map.data.size()) == map.shape.numel();
}

struct Format {
  std::string name, ext;
  Bytes valid;
  std::function<bool(const std::string&)> read;  // true when what it returned is well formed
};

}  // namespace

TEST_CASE("6000 mutated files of every input format end in an image or a cogstereo::Error") {
  auto image = [](const std::string& p) { return wellFormed(readImage8(p)); };
  const std::string calib =
      "cam0=[1733.74 0 792.27; 0 1733.74 541.89; 0 0 1]\ncam1=[1733.74 0 792.27; 0 1733.74 541.89; 0 0 1]\n"
      "doffs=0\nbaseline=536.62\nwidth=1920\nheight=1080\n";
  cv::Mat mask(24, 32, CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 0, 8, 8)).setTo(128);
  const std::vector<Format> formats = {
      {"PNG RGB", ".png", encode(".png", pattern(24, 32, CV_8UC3)), image},
      {"PNG 16-bit grey", ".png", encode(".png", pattern(24, 32, CV_16U)), image},
      {"JPEG", ".jpg", encode(".jpg", pattern(24, 32, CV_8UC3)), image},
      {"BMP", ".bmp", encode(".bmp", pattern(24, 32, CV_8UC3)), image},
      {"PPM", ".ppm", encode(".ppm", pattern(24, 32, CV_8UC3)), image},
      {"PGM 16-bit", ".pgm", encode(".pgm", pattern(24, 32, CV_16U)), image},
      {"PFM colour image", ".pfm", pfmBytes(24, 32, 3), image},
      {"PFM ground truth", ".pfm", pfmBytes(24, 32, 1),
       [](const std::string& p) { return wellFormed(readGroundTruth(p)); }},
      {"KITTI disparity PNG", ".png", encode(".png", pattern(24, 32, CV_16U)),
       [](const std::string& p) { return wellFormed(readKittiPng(p)); }},
      {"mask PNG", ".png", encode(".png", mask), [](const std::string& p) { return wellFormed(readMask(p)); }},
      {"calib.txt", ".txt", textBytes(calib),
       [](const std::string& p) {
         readStereoCalib(p);  // checks the camera it read
         return true;
       }},
  };
  const fs::path dir = fs::temp_directory_path() / ("cogstereo_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // COGSTEREO_FUZZ_SEED and COGSTEREO_FUZZ_SCALE (a multiple of the case count) run other and
  // longer campaigns by hand; CI runs the default 6000 cases.
  const char* seed = std::getenv("COGSTEREO_FUZZ_SEED");
  const char* scaleText = std::getenv("COGSTEREO_FUZZ_SCALE");
  const int scale = scaleText ? std::max(1, std::atoi(scaleText)) : 1;
  std::mt19937 rng(seed ? static_cast<uint32_t>(std::strtoul(seed, nullptr, 10)) : 20261224u);
  int cases = 0, read = 0, refused = 0;
  for (const Format& f : formats) {
    const fs::path path = dir / ("case" + f.ext);
    for (int i = 0; i < scale * (f.name == "calib.txt" ? 500 : 550); ++i, ++cases) {
      const Bytes bytes = mutate(f.valid, rng);
      std::ofstream(path, std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      try {
        const bool wellFormedResult = f.read(path.string());  // outside CHECK, which would catch what it throws
        CHECK_MESSAGE(wellFormedResult, f.name << " case " << i << " read a malformed result");
        ++read;
      } catch (const Error& e) {
        ++refused;
        CHECK_MESSAGE(std::string(e.what()).find(path.string()) != std::string::npos,
                      f.name << " case " << i << ": the error does not name the file: " << e.what());
      } catch (const std::exception& e) {
        FAIL(f.name << " case " << i << " threw a " << typeid(e).name() << ": " << e.what());
      }
    }
  }
  fs::remove_all(dir);
  CHECK(cases == 6000 * scale);
  MESSAGE(cases << " cases: " << read << " read, " << refused << " refused with a cogstereo::Error");
  CHECK(refused > cases / 4);  // the mutations do reach the checks
}
