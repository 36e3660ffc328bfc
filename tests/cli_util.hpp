#pragma once
// Running the cogstereo command as a user would, for the command-line tests.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cogstereo/weights.hpp"

namespace clitest {

namespace fs = std::filesystem;
using namespace cogstereo;

inline fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("cogstereo_cli_" + std::to_string(::getpid()) + "_" + name);
}

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

struct Run {
  int code;
  std::string err, out;
};

// env: "NAME=value ..." set for this run alone.
inline Run cli(const std::string& args, const std::string& env = "") {
  const fs::path err = tmp("stderr"), out = tmp("stdout");
  const std::string cmd =
      env + " '" COGSTEREO_CLI_PATH "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Run r{WEXITSTATUS(status), slurp(err), slurp(out)};
  fs::remove(err);
  fs::remove(out);
  return r;
}

// A binary PPM (P6) test image: gradients, so depth is not constant; `shift` moves the pattern
// left, so that a pair made with two shifts has a disparity.
inline std::string writePpm(int w, int h, const std::string& name = "image.ppm", int shift = 0) {
  const fs::path p = tmp(name);
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f << "P6\n" << w << " " << h << "\n255\n";
  for (int y = 0; y < h; ++y)
    for (int x0 = 0; x0 < w; ++x0) {
      const int x = x0 + shift;
      f.put(static_cast<char>(x * 4)).put(static_cast<char>(y * 4)).put(static_cast<char>((x * y) & 255));
    }
  return p.string();
}

// Seeded weights with a golden's key list: dav2-tiny by default, or igev-tiny.
inline std::string tinyWeights(const std::string& golden = "dav2-tiny_56x84", const std::string& family = "dav2") {
  WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/" + golden + ".safetensors");
  const std::string path = tmp(golden + ".safetensors").string();
  writeSeededWeightsOfGolden(path, 13, g, family);
  return path;
}

}  // namespace clitest
