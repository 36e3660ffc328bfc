// --shard I/N's parser and split (runtime/cli/shard.cpp), in-process.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "cli/args.hpp"
#include "cli/shard.hpp"

using namespace cogstereo;

TEST_CASE("--shard I/N splits a list by index mod N, and other values are usage errors") {
  const cli::Shard s = cli::parseShard("1/3");
  CHECK(s.index == 1);
  CHECK(s.count == 3);
  std::vector<size_t> owned;
  for (size_t i = 0; i < 8; ++i)
    if (s.owns(i)) owned.push_back(i);
  CHECK(owned == std::vector<size_t>{1, 4, 7});
  CHECK(cli::parseShard("0/1").owns(5));
  for (const char* bad : {"3/3", "1", "/2", "1/", "-1/2", "1/0", "a/b", "1/2/3", "1/9999999"}) {
    CAPTURE(bad);
    bool threw = false;
    try {
      cli::parseShard(bad);
    } catch (const cli::UsageError& e) {
      threw = true;
      CHECK(e.message ==
            std::string("--shard must be I/N with 0 <= I < N (shard I of N, counted from 0), got '") + bad + "'");
    }
    CHECK(threw);
  }
}
