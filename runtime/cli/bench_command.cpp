// cogstereo bench: benchmarks of the runtime on a device (runtime/bench/). `peaks` measures the
// device, `model` times a whole network, `kernels` every unique kernel shape the networks run;
// `soak` runs one for long, `--compare` sets saved runs side by side.
#include <cstdio>
#include <cstring>
#include <fstream>

#include "bench/compare.hpp"
#include "bench/kernel_report.hpp"
#include "bench/model_bench.hpp"
#include "bench/report.hpp"
#include "bench/roofline.hpp"
#include "bench/soak.hpp"
#include "cli/commands.hpp"
#include "cogstereo/error.hpp"
#include "vk/device_info.hpp"

namespace cogstereo::cli {

namespace {

const char* kUsage =
    "usage: cogstereo bench peaks [options]          the device's FLOPS, bandwidths and latencies\n"
    "       cogstereo bench model [options]          a whole network: latency, compile, memory, per-op time\n"
    "       cogstereo bench kernels [options]        every kernel shape the networks run, under the roofline\n"
    "       cogstereo bench soak [options]           1000 runs and 100 compile cycles: memory flat, bits fixed\n"
    "       cogstereo bench --compare A.json B.json...  saved runs of one kind side by side\n"
    "(cogstereo bench MODE --help lists a mode's options)\n";

std::optional<bool> onOff(const Args& args, const std::string& name) {
  const auto v = args.get(name);
  if (!v) return std::nullopt;
  if (*v == "on") return true;
  if (*v == "off") return false;
  throw UsageError{"--" + name + " must be on or off, got '" + *v + "'"};
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

// The options `model` and `kernels` share: the network's size and the compile switches.
void addNetworkOptions(Args& args) {
  args.option("height", "H", "image height (default 480)")
      .option("width", "W", "image width (default 640)")
      .option("iters", "N", "GRU iterations of a stereo network (default 32)")
      .option("input-size", "N", "DAv2's short side, a multiple of 14 (default 518)")
      .option("warmup", "N", "untimed runs first (default 1)")
      .option("shared", "on|off", "force the shared-memory kernels on or off")
      .option("winograd", "on|off", "force Winograd 3x3 convolutions on or off")
      .option("subgroup", "on|off", "allow gemm_subgroup (default on)")
      .option("warmup-helpers", "N",
              "helper devices compiling pipelines beside the warm-up (default: host threads - 1 on lavapipe, else 0)")
      .option("command-buffer-ms", "MS",
              "the most estimated GPU time per command buffer (default 100 on GPUs, unbounded on CPU drivers)");
  addPrecisionOption(args);
}

bench::NetworkShape networkShape(const Args& args) {
  bench::NetworkShape s;
  s.height = args.integer("height", 480, 32, 8192);
  s.width = args.integer("width", 640, 32, 8192);
  s.iterations = static_cast<int>(args.integer("iters", 32, 1, 1000));
  s.inputSize = args.integer("input-size", 518, 14, 8190);
  if (s.inputSize % 14)
    throw UsageError{"--input-size must be a multiple of 14 (the patch size), got " + std::to_string(s.inputSize)};
  return s;
}

CompileOptions compileSwitches(const Args& args) {
  CompileOptions c;
  c.useSharedMemory = onOff(args, "shared");
  c.winograd = onOff(args, "winograd");
  c.subgroupGemm = onOff(args, "subgroup").value_or(true);
  c.commandBufferBudgetMs = args.number("command-buffer-ms");
  if (args.has("warmup-helpers")) c.warmupHelpers = static_cast<unsigned>(args.integer("warmup-helpers", 0, 0, 256));
  c.precision = precisionOption(args);
  c.fp16Arithmetic = fp16ArithmeticOption(args);
  if (c.commandBufferBudgetMs && *c.commandBufferBudgetMs <= 0)
    throw UsageError{"--command-buffer-ms must be a positive time, got " + *args.get("command-buffer-ms")};
  return c;
}

std::string sizeText(const bench::NetworkShape& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

int modelBench(int argc, char** argv) {
  Args args("bench model",
            "Times a whole network on the device: compile with cold and warm caches, latency over --reps runs after "
            "--warmup (min, median, p90, max), back-to-back throughput, device memory, and each op family's, "
            "stage's and node's GPU time from a profiled run. Seeded weights unless --weights is given.");
  args.option("model", "NAME",
              "dav2-vits|dav2-vitb|dav2-vitl|igev|selective-igev|raft-stereo|raft-stereo-realtime|\n"
              "cogstereo-vits|cogstereo-vitb|cogstereo-vitl (default igev)")
      .option("weights", "W.safetensors", "a converted weights file instead of seeded weights")
      .option("reps", "N", "timed runs (default 5)")
      .option("top", "N", "slowest nodes, and costliest pipelines of each compile, listed (default 10)")
      .option("ab", "SWITCH",
              "same-run A/B instead: winograd, shared, subgroup or fp16-arithmetic (under fp16) on (A) and off\n"
              "(B), or fp16 (A) against fp32 (B), runs alternated A, B, A, B...")
      .flag("roofline", "also measure the device's peaks and give each op family's share of the roofline")
      .option("plot", "FILE.svg",
              "draw the roofline with every node as a point and the op families' time (implies --roofline)")
      .option("json", "FILE", "write the results as JSON (what --compare reads)")
      .option("csv", "FILE", "write every node's time, GFLOP and GB as CSV");
  addNetworkOptions(args);
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 3)) return 0;
  bench::ModelBenchOptions o;
  o.model = args.get("model").value_or("igev");
  o.weights = args.get("weights").value_or("");
  o.shape = networkShape(args);
  o.warmup = static_cast<int>(args.integer("warmup", 1, 0, 1000));
  o.reps = static_cast<int>(args.integer("reps", 5, 1, 100000));
  o.context = contextOptions(args);
  o.peaks = args.has("roofline") || args.has("plot");
  if (auto ab = args.get("ab")) {
    for (const char* other :
         {"shared", "winograd", "subgroup", "precision", "fp16-arithmetic", "roofline", "plot", "csv"})
      if (args.has(other))
        throw UsageError{std::string("--ab ") + *ab + " runs two builds: --" + other + " does not apply"};
    const bench::AbResult r = bench::benchModelAb(o, *ab);
    bench::printAb(stdout, r);
    if (auto path = args.get("json")) writeText(*path, bench::abJson(r, o));
    return 0;
  }
  o.compile = compileSwitches(args);
  const bench::ModelBenchResult r = bench::benchModel(o);
  bench::printModel(stdout, r, static_cast<int>(args.integer("top", 10, 0, 100000)));
  if (auto path = args.get("json")) writeText(*path, bench::modelJson(r, o));
  if (auto path = args.get("csv")) bench::writeNodesCsv(*path, r);
  if (auto path = args.get("plot")) {
    if (r.nodes.empty()) throw Error(ErrorKind::Unsupported, "no per-node times to plot: the device has no timestamps");
    writeText(*path, bench::rooflineSvg(bench::Roofline::of(*r.peaks), r.nodes, bench::familyTimes(r.nodes),
                                        r.model + " on " + r.device + " (" + sizeText(o.shape) + ", " +
                                            std::to_string(r.nodes.size()) + " nodes)"));
  }
  return 0;
}

std::vector<std::string> modelList(const std::string& text) {
  if (text == "all") return bench::builtinModels();
  std::vector<std::string> models;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    if (comma == start) throw UsageError{"--model '" + text + "' has an empty name"};
    models.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return models;
}

int kernelsBench(int argc, char** argv) {
  Args args("bench kernels",
            "Every unique kernel shape the networks run (op, shaders, tensor shapes and attributes, taken from the "
            "model graphs), timed in place with GPU timestamps over --reps profiled runs: per call its time, "
            "GFLOPS, GB/s, arithmetic intensity and share of the roofline bound from the device's peaks, measured "
            "in the same run. Seeded weights.");
  args.option("model", "NAMES", "comma-separated models, or all (default igev)")
      .option("weights", "W.safetensors", "a converted weights file's network instead of --model")
      .option("reps", "N", "profiled runs, and peak measurements (default 3)")
      .option("filter", "TEXT", "only kernels whose op or shader names contain TEXT (e.g. attention, conv_gemm)")
      .option("top", "N", "kernels listed, most total time first (default 30)")
      .option("plot", "FILE.svg", "draw the roofline with every kernel shape as a point and the ops' time as bars")
      .option("json", "FILE", "write the results as JSON (what --compare reads)")
      .option("csv", "FILE", "write every kernel shape's figures as CSV");
  addNetworkOptions(args);
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 3)) return 0;
  bench::KernelBenchOptions o;
  o.models = modelList(args.get("model").value_or("igev"));
  o.weights = args.get("weights").value_or("");
  if (!o.weights.empty() && args.has("model")) throw UsageError{"--weights and --model name two networks: give one"};
  o.shape = networkShape(args);
  o.warmup = static_cast<int>(args.integer("warmup", 1, 0, 1000));
  o.reps = static_cast<int>(args.integer("reps", 3, 1, 100000));
  o.filter = args.get("filter").value_or("");
  o.context = contextOptions(args);
  o.compile = compileSwitches(args);
  const bench::KernelBenchResult r = bench::benchKernels(o);
  bench::printKernels(stdout, r, static_cast<int>(args.integer("top", 30, 0, 1000000)));
  if (auto path = args.get("json")) writeText(*path, bench::kernelsJson(r, o));
  if (auto path = args.get("csv")) bench::writeKernelsCsv(*path, r);
  if (auto path = args.get("plot")) {
    std::string models;
    for (const std::string& m : r.models) models += (models.empty() ? "" : ", ") + m;
    writeText(*path, bench::rooflineSvg(bench::Roofline::of(r.peaks), bench::kernelPoints(r), bench::kernelFamilies(r),
                                        models + " on " + r.device + " (" + sizeText(o.shape) + ", " +
                                            std::to_string(r.kernels.size()) + " kernel shapes)"));
  }
  return 0;
}

int peaksBench(int argc, char** argv) {
  Args args("bench peaks",
            "Measures what the device can do with synthetic kernels: fp32 and fp16 multiply-add throughput, device "
            "memory bandwidth (copy and read, as the kernels access it), upload and download through staging "
            "memory, an empty dispatch's GPU time and the wall time from submit to fence.");
  args.option("reps", "N", "measurements of each figure (default 5)")
      .option("json", "FILE", "write them as JSON (what --compare reads)")
      .option("csv", "FILE", "write them as CSV");
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 3)) return 0;
  Context ctx(contextOptions(args));
  const DeviceInfo& d = ctx.device();
  const std::string driver = vk::driverDescription(d);
  const bench::Peaks p = bench::measurePeaks(ctx, static_cast<int>(args.integer("reps", 5, 1, 10000)));
  bench::printPeaks(stdout, p, d.name);
  if (auto path = args.get("json")) writeText(*path, bench::peaksJson(p, d.name, driver));
  if (auto path = args.get("csv")) bench::writePeaksCsv(*path, p, d.name, driver);
  return 0;
}

int soakBench(int argc, char** argv) {
  Args args("bench soak",
            "A long run: back-to-back inferences on one compiled network, then compile/run/destroy cycles,\n"
            "with host RSS and the device memory the runtime holds before and after each, and every output\n"
            "compared bit for bit with the first. Exit status 1 if any differs.");
  args.option("model", "NAME", "a built-in configuration on seeded weights (default igev)")
      .option("weights", "W.safetensors", "a converted file instead")
      .option("height", "H", "image height (default 64)")
      .option("width", "W", "image width (default 96)")
      .option("iters", "N", "GRU iterations of stereo networks (default 2)")
      .option("input-size", "N", "DAv2's short side, a multiple of 14 (default 70)")
      .option("runs", "N", "inferences on one executor (default 1000)")
      .option("cycles", "N", "compile/run/destroy cycles (default 100)");
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 3)) return 0;
  bench::SoakOptions o;
  o.model = args.get("model").value_or("igev");
  o.weights = args.get("weights").value_or("");
  if (!o.weights.empty() && args.has("model")) throw UsageError{"--weights and --model name two networks: give one"};
  o.shape.height = args.integer("height", 64, 32, 8192);
  o.shape.width = args.integer("width", 96, 32, 8192);
  o.shape.iterations = static_cast<int>(args.integer("iters", 2, 1, 1000));
  o.shape.inputSize = args.integer("input-size", 70, 14, 8190);
  if (o.shape.inputSize % 14) throw UsageError{"--input-size must be a multiple of 14"};
  o.runs = static_cast<int>(args.integer("runs", 1000, 1, 1000000));
  o.cycles = static_cast<int>(args.integer("cycles", 100, 0, 100000));
  Context ctx(contextOptions(args));
  const bench::SoakResult r = bench::runSoak(ctx, o);
  bench::printSoak(stdout, r);
  return r.mismatches ? 1 : 0;
}

}  // namespace

int benchCommand(int argc, char** argv) {
  if (argc < 3 || !std::strcmp(argv[2], "--help") || !std::strcmp(argv[2], "-h")) {
    std::fputs(kUsage, argc < 3 ? stderr : stdout);
    return argc < 3 ? 2 : 0;
  }
  if (!std::strcmp(argv[2], "model")) return modelBench(argc, argv);
  if (!std::strcmp(argv[2], "kernels")) return kernelsBench(argc, argv);
  if (!std::strcmp(argv[2], "peaks")) return peaksBench(argc, argv);
  if (!std::strcmp(argv[2], "soak")) return soakBench(argc, argv);
  if (!std::strcmp(argv[2], "--compare")) {
    std::vector<std::string> files(argv + 3, argv + argc);
    bench::printComparison(stdout, files);
    return 0;
  }
  throw UsageError{std::string("unknown mode '") + argv[2] + "' (expected peaks, model, kernels, soak or --compare)"};
}

}  // namespace cogstereo::cli
