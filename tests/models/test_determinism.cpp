// The same graph gives the same bits across runs and across lavapipe thread counts.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cogstereo/dav2.hpp"
#include "test_util.hpp"

namespace {
std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string digestWithThreads(int threads, const std::string& extra = "") {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string out =
      (dir / ("cogstereo_digest_" + std::to_string(threads) + "_" + std::to_string(::getpid()))).string();
  const std::string cmd =
      "LP_NUM_THREADS=" + std::to_string(threads) + " '" GRAPH_DIGEST_PATH "' '" + out + "' " + extra;
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::string bits = readAll(out);
  std::filesystem::remove(out);
  return bits;
}
}  // namespace

TEST_CASE("LP_NUM_THREADS=1 and 2 give bit-identical outputs, run after run") {
  const std::string one = digestWithThreads(1);
  const std::string two = digestWithThreads(2);
  const std::string twoAgain = digestWithThreads(2);
  REQUIRE(one.size() > 1000);
  CHECK(one == two);
  CHECK(two == twoAgain);
}

TEST_CASE("Winograd convolutions give bit-identical outputs across runs and LP_NUM_THREADS=1 and 2") {
  const std::string one = digestWithThreads(1, "--winograd");
  const std::string two = digestWithThreads(2, "--winograd");
  REQUIRE(one.size() == 2 * 30 * 23 * 29 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--winograd"));
}

TEST_CASE("LU-KSS gives bit-identical anchor graphs and alignments across runs and LP_NUM_THREADS=1 and 2") {
  const std::string one = digestWithThreads(1, "--lukss");
  const std::string two = digestWithThreads(2, "--lukss");
  REQUIRE(one.size() == 2 * (17 + 1) * 61 * 83 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--lukss"));
}

namespace {
// Seeded weights with the key list of a golden file.
std::string seededFromGolden(const std::string& golden, const std::string& family) {
  using namespace cogstereo;
  WeightStore g(std::string(COGSTEREO_TEST_DATA) + "/" + golden + ".safetensors");
  const std::string path =
      (std::filesystem::temp_directory_path() / ("cogstereo_det_" + family + std::to_string(::getpid()))).string();
  writeSeededWeightsOfGolden(path, 13, g, family);
  return path;
}
}  // namespace

TEST_CASE("Depth-Anything-V2 gives bit-identical depth across runs and LP_NUM_THREADS=1 and 2") {
  const std::string weights = seededFromGolden("dav2-tiny_56x84", "dav2");
  const std::string one = digestWithThreads(1, "--dav2 '" + weights + "'");
  const std::string two = digestWithThreads(2, "--dav2 '" + weights + "'");
  REQUIRE(one.size() == 40 * 50 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--dav2 '" + weights + "'"));
  std::filesystem::remove(weights);
}

TEST_CASE("IGEV-Stereo gives bit-identical disparity across runs and LP_NUM_THREADS=1 and 2") {
  const std::string weights = seededFromGolden("igev-tiny_64x96", "igev");
  const std::string one = digestWithThreads(1, "--igev '" + weights + "'");
  const std::string two = digestWithThreads(2, "--igev '" + weights + "'");
  REQUIRE(one.size() == 48 * 70 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--igev '" + weights + "'"));
  std::filesystem::remove(weights);
}

TEST_CASE("Selective-IGEV gives bit-identical disparity across runs and LP_NUM_THREADS=1 and 2") {
  // graph_digest's --igev runs IgevStereo, which runs whichever of the two the file holds.
  const std::string weights = seededFromGolden("selective-igev-tiny_64x96", "selective-igev");
  const std::string one = digestWithThreads(1, "--igev '" + weights + "'");
  const std::string two = digestWithThreads(2, "--igev '" + weights + "'");
  REQUIRE(one.size() == 48 * 70 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--igev '" + weights + "'"));
  std::filesystem::remove(weights);
}

TEST_CASE("RAFT-Stereo gives bit-identical disparity across runs and LP_NUM_THREADS=1 and 2") {
  const std::string weights = seededFromGolden("raft-stereo-tiny_64x96", "raft-stereo");
  const std::string one = digestWithThreads(1, "--raft-stereo '" + weights + "'");
  const std::string two = digestWithThreads(2, "--raft-stereo '" + weights + "'");
  REQUIRE(one.size() == 48 * 70 * 4);
  CHECK(one == two);
  CHECK(two == digestWithThreads(2, "--raft-stereo '" + weights + "'"));
  std::filesystem::remove(weights);
}

// On IGEV and on RAFT-Stereo, whose adapter reads the correlation lookup and whose U goes
// through the convex upsampling.
TEST_CASE("CogStereo gives bit-identical disparity and uncertainty across runs and LP_NUM_THREADS=1 and 2") {
  for (const char* golden : {"cogstereo-tiny_64x96", "cogstereo-raft-tiny_64x96"}) {
    CAPTURE(golden);
    const std::string weights = seededFromGolden(golden, "cogstereo");
    const std::string one = digestWithThreads(1, "--cogstereo '" + weights + "'");
    const std::string two = digestWithThreads(2, "--cogstereo '" + weights + "'");
    REQUIRE(one.size() == 2 * 48 * 70 * 4);
    CHECK(one == two);
    CHECK(two == digestWithThreads(2, "--cogstereo '" + weights + "'"));
    std::filesystem::remove(weights);
  }
}
