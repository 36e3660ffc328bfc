// The cogstereo command line: dispatches to the command named first.
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "cli/commands.hpp"
#include "cogstereo/error.hpp"

namespace {

const char* kUsage =
    "usage: cogstereo <command> [options]   (cogstereo <command> --help for its options)\n"
    "\n"
    "commands:\n"
    "  devices      list the Vulkan devices and what the runtime reads from each\n"
    "  mono         relative depth from one image with Depth-Anything-V2\n"
    "  stereo       disparity from a rectified stereo pair with CogStereo or IGEV-Stereo\n"
    "  eval         a stereo network's errors on Middlebury, KITTI 2012/2015, ETH3D or one pair\n"
    "  demo         CogStereo on the bundled Middlebury Motorcycle pair, with its errors\n"
    "  conformance  the runtime's kernels and models as a test suite for the Vulkan driver\n"
    "  bench        benchmarks: a whole network's latency, compile time, memory and per-op time\n"
    "  graph-demo   run a small conv/linear graph on the device and check it against the CPU\n"
    "               reference\n";

struct Command {
  const char* name;
  int (*run)(int, char**);
};

#if !COGSTEREO_WITH_OPENCV
// The commands that read and write pictures and evaluate need cogstereo_tools, which needs OpenCV.
int withoutOpenCv(int, char** argv) {
  std::fprintf(stderr,
               "cogstereo %s: this cogstereo was built without OpenCV (-DCOGSTEREO_WITH_OPENCV=OFF), and %s "
               "needs it for its pictures and evaluation; devices, graph-demo, conformance and bench work without "
               "it. Build with libopencv-dev installed for the others.\n",
               argv[1], argv[1]);
  return 1;
}
namespace tools {
constexpr auto monoCommand = withoutOpenCv, stereoCommand = withoutOpenCv, evalCommand = withoutOpenCv,
               demoCommand = withoutOpenCv;
}
#else
namespace tools = cogstereo::cli;
#endif

constexpr Command kCommands[] = {{"devices", cogstereo::cli::devicesCommand},
                                 {"mono", tools::monoCommand},
                                 {"stereo", tools::stereoCommand},
                                 {"eval", tools::evalCommand},
                                 {"demo", tools::demoCommand},
                                 {"graph-demo", cogstereo::cli::graphDemoCommand},
                                 {"conformance", cogstereo::cli::conformanceCommand},
                                 {"bench", cogstereo::cli::benchCommand}};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    try {
      return c.run(argc, argv);
    } catch (const cogstereo::cli::UsageError& e) {
      std::fprintf(stderr, "cogstereo %s: %s (see cogstereo %s --help)\n", c.name, e.message.c_str(), c.name);
      return 2;
    } catch (const cogstereo::Error& e) {
      std::fprintf(stderr, "cogstereo %s: %s\n", c.name, e.what());
      return 1;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "cogstereo %s: out of host memory: an allocation failed (smaller images need less)\n",
                   c.name);
      return 1;
    } catch (const std::exception& e) {  // a library's own exception (OpenCV's, the standard library's)
      std::fprintf(stderr, "cogstereo %s: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "cogstereo: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}
