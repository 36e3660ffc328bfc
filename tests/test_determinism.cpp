// The same graph gives the same bits across runs and across lavapipe thread counts.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_util.hpp"

namespace {
std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string digestWithThreads(int threads) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string out = (dir / ("cogstereo_digest_" + std::to_string(threads) + "_" + std::to_string(::getpid()))).string();
  const std::string cmd = "LP_NUM_THREADS=" + std::to_string(threads) + " '" GRAPH_DIGEST_PATH "' '" + out + "'";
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
