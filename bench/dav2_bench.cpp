// Depth-Anything-V2 on the device: whole-model time and the five slowest nodes, with seeded
// weights of the public configuration (speed does not depend on the values).
//   cogstereo-bench-dav2 [--model dav2-vits] [--height 480 --width 640] [--input-size 518]
//                        [--reps 3] [--device N|NAME]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "cogstereo/cogstereo.hpp"
#include "cogstereo/dav2.hpp"

using namespace cogstereo;

int main(int argc, char** argv) {
  std::string model = "dav2-vits";
  int height = 480, width = 640, inputSize = 518, reps = 3;
  ContextOptions ctxOptions;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--model")
      model = v;
    else if (a == "--height")
      height = std::stoi(v);
    else if (a == "--width")
      width = std::stoi(v);
    else if (a == "--input-size")
      inputSize = std::stoi(v);
    else if (a == "--reps")
      reps = std::max(1, std::stoi(v));
    else if (a == "--device")
      ctxOptions.device = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    const Dav2Config cfg = Dav2Config::builtin(model);
    const std::string weights =
        (std::filesystem::temp_directory_path() / ("cogstereo_bench_" + model + ".safetensors")).string();
    writeSeededWeights(weights, 1, cfg.expectedWeights(),
                       {{"family", "dav2"}, {"model", model}, {"config", cfg.toJson()}});
    Context ctx(ctxOptions);
    CompileOptions options;
    options.profile = true;
    const auto c0 = std::chrono::steady_clock::now();
    DepthAnythingV2 net(ctx, weights, height, width, inputSize, options);
    const double compileMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
    Image8 image{height, width, std::vector<unsigned char>(static_cast<size_t>(height) * width * 3)};
    for (size_t i = 0; i < image.bgr.size(); ++i) image.bgr[i] = static_cast<unsigned char>((i * 2654435761u) >> 24);

    std::vector<double> wall;
    std::map<std::string, double> nodeMs;  // summed over runs
    double gflop = 0;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      net.run(image);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      gflop = 0;
      for (const auto& t : net.executor().lastTimings()) {
        nodeMs[t.node + " (" + t.op + ")"] += t.ms / reps;
        gflop += t.gflop;
      }
    }
    std::sort(wall.begin(), wall.end());
    std::printf("%s %dx%d (input size %d) on %s: median %.3f s over %d runs (%.1f GFLOP), compile %.0f ms\n",
                model.c_str(), width, height, inputSize, ctx.device().name.c_str(), wall[wall.size() / 2], reps, gflop,
                compileMs);
    std::vector<std::pair<double, std::string>> top;
    for (const auto& [name, ms] : nodeMs) top.emplace_back(ms, name);
    std::sort(top.rbegin(), top.rend());
    std::map<std::string, double> byOp;
    for (const auto& [ms, name] : top) byOp[name.substr(name.rfind('(') + 1, name.size() - name.rfind('(') - 2)] += ms;
    std::printf("five slowest nodes:\n");
    for (size_t i = 0; i < std::min<size_t>(5, top.size()); ++i)
      std::printf("  %8.1f ms  %s\n", top[i].first, top[i].second.c_str());
    std::printf("by op:\n");
    for (const auto& [op, ms] : byOp) std::printf("  %8.1f ms  %s\n", ms, op.c_str());
    std::filesystem::remove(weights);
  } catch (const Error& e) {
    std::fprintf(stderr, "cogstereo-bench-dav2: %s\n", e.what());
    return 1;
  }
  return 0;
}
