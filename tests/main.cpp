// doctest main. Every test shares one Context with the validation layer enabled. ctest runs
// each test case in its own process, and a process that saw any validation message exits
// non-zero, so that message fails the test case that caused it.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <memory>

#include "test_util.hpp"

namespace {
std::unique_ptr<cogstereo::Context> sharedContext;
}

namespace testutil {
Context& context() {
  if (!sharedContext) {
    ContextOptions o;
    o.validation = true;
    sharedContext = std::make_unique<Context>(o);
  }
  return *sharedContext;
}
}  // namespace testutil

int main(int argc, char** argv) {
  doctest::Context runner(argc, argv);
  int failed = runner.run();
  if (sharedContext) {
    const auto messages = sharedContext->validationMessages();
    if (!messages.empty()) {
      std::fprintf(stderr, "FAILED: %zu Vulkan validation messages (first: %s)\n", messages.size(),
                   messages[0].c_str());
      failed = failed ? failed : 1;
    }
    sharedContext.reset();
  }
  return failed;
}
