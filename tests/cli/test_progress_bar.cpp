// The command line's progress bar: drawn on a terminal only, and only after its delay.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "cli/progress_bar.hpp"

using cogstereo::cli::ProgressBar;

namespace {

// What a bar writes to a file while it lives, updated with (1, 4) then (4, 4).
std::string drawn(bool terminal, double delaySeconds) {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  {
    ProgressBar bar("stereo", f, terminal, delaySeconds);
    bar.update(1, 4);
    bar.update(4, 4);
  }
  std::string text(static_cast<size_t>(std::ftell(f)), '\0');
  std::rewind(f);
  CHECK(std::fread(text.data(), 1, text.size(), f) == text.size());
  std::fclose(f);
  return text;
}

}  // namespace

TEST_CASE("the progress bar draws on a terminal after its delay, and ends its line") {
  const std::string text = drawn(true, 0.0);
  CHECK(text.find("\rstereo [" + std::string(7, '#') + std::string(23, '.') + "] 1/4 ") == 0);
  CHECK(text.find("\rstereo [" + std::string(30, '#') + "] 4/4 ") != std::string::npos);
  CHECK(text.find(" s\n") == text.size() - 3);  // elapsed seconds, then the line ends
  CHECK(drawn(false, 0.0).empty());             // not a terminal: nothing
  CHECK(drawn(true, 3600.0).empty());           // a short run: nothing
}
