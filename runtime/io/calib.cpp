// Stereo calibration files: Middlebury's calib.txt and KITTI's rectified projection matrices.
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo {

namespace {

// "key=value" (Middlebury) and "key: value" (KITTI) lines, by key.
std::map<std::string, std::string> readKeyValues(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(ErrorKind::Io, "cannot read calibration '" + path + "'");
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(f, line)) {
    const size_t sep = line.find_first_of("=:");
    if (sep == std::string::npos) continue;
    std::string key = line.substr(0, sep);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    kv[key] = line.substr(sep + 1);
  }
  return kv;
}

// The numbers in a value, brackets and semicolons read as spaces.
std::vector<double> numbers(const std::string& path, const std::string& key, std::string text, size_t expected) {
  for (char& c : text)
    if (c == '[' || c == ']' || c == ';') c = ' ';
  std::istringstream in(text);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  if (v.size() != expected || !in.eof())
    throw Error(ErrorKind::InvalidArgument, "calibration '" + path + "': " + key + " must hold " +
                                                std::to_string(expected) + " numbers, got '" + text + "'");
  return v;
}

}  // namespace

StereoCamera readStereoCalib(const std::string& path) {
  const auto kv = readKeyValues(path);
  StereoCamera cam;
  if (kv.count("cam0")) {  // Middlebury: cam0=[f 0 cx; 0 f cy; 0 0 1], baseline in mm
    const auto k = numbers(path, "cam0", kv.at("cam0"), 9);
    cam.focal = k[0];
    cam.cx = k[2];
    cam.cy = k[5];
    if (!kv.count("baseline"))
      throw Error(ErrorKind::InvalidArgument, "calibration '" + path + "' has cam0 but no baseline=");
    cam.baseline = numbers(path, "baseline", kv.at("baseline"), 1)[0];
    if (kv.count("doffs")) cam.doffs = numbers(path, "doffs", kv.at("doffs"), 1)[0];
  } else {  // KITTI: 3x4 projections of the rectified left and right colour cameras
    const char* pairs[][2] = {{"P_rect_02", "P_rect_03"}, {"P2", "P3"}};
    bool found = false;
    for (const auto& p : pairs) {
      if (!kv.count(p[0]) || !kv.count(p[1])) continue;
      const auto l = numbers(path, p[0], kv.at(p[0]), 12), r = numbers(path, p[1], kv.at(p[1]), 12);
      cam.focal = l[0];
      cam.cx = l[2];
      cam.cy = l[6];
      cam.baseline = cam.focal != 0.0 ? (l[3] - r[3]) / cam.focal : 0.0;  // P[0][3] = -f * tx
      found = true;
      break;
    }
    if (!found)
      throw Error(ErrorKind::InvalidArgument, "calibration '" + path +
                                                  "' is neither Middlebury's calib.txt (cam0=, baseline=) nor KITTI's "
                                                  "(P_rect_02/P_rect_03 or P2/P3)");
  }
  try {
    checkStereoCamera(cam);
  } catch (const Error& e) {
    throw Error(e.kind(), "calibration '" + path + "': " + e.what());
  }
  return cam;
}

void checkStereoCamera(const StereoCamera& camera) {
  if (!(camera.focal > 0.0) || !std::isfinite(camera.focal))
    throw Error(ErrorKind::InvalidArgument,
                "the focal length must be a positive number of pixels, got " + std::to_string(camera.focal));
  if (!(camera.baseline > 0.0) || !std::isfinite(camera.baseline))
    throw Error(ErrorKind::InvalidArgument, "the baseline must be positive, got " + std::to_string(camera.baseline));
  for (const auto& [name, value] : {std::pair{"cx", camera.cx}, std::pair{"cy", camera.cy},
                                    std::pair{"doffs", std::optional<double>(camera.doffs)}})
    if (value && !std::isfinite(*value))
      throw Error(ErrorKind::InvalidArgument,
                  std::string("the camera's ") + name + " must be finite, got " + std::to_string(*value));
}

}  // namespace cogstereo
