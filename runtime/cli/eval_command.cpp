// cogstereo eval: a stereo network's errors on a benchmark's training scenes, or on one pair.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cli/shard.hpp"
#include "cli/stereo_model.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/eval_shards.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo::cli {

namespace {

std::vector<EvalScene> scenesFromArgs(const Args& args) {
  const bool dataset = args.has("dataset") || args.has("root");
  const bool pair = args.has("left") || args.has("right") || args.has("gt") || args.has("mask");
  if (dataset && pair) throw UsageError{"give either --dataset and --root, or --left, --right and --gt, not both"};
  if (dataset) {
    if (!args.has("dataset") || !args.has("root")) throw UsageError{"--dataset and --root go together"};
    Benchmark b;
    try {
      b = parseBenchmark(args.value("dataset"));
    } catch (const Error& e) {
      throw UsageError{std::string("--dataset: ") + e.what()};
    }
    std::vector<EvalScene> scenes = findScenes(b, args.value("root"));
    const auto most =
        static_cast<size_t>(args.integer("max-scenes", static_cast<long long>(scenes.size()), 1, 1 << 30));
    if (scenes.size() > most) scenes.resize(most);
    return scenes;
  }
  if (!args.has("left") || !args.has("right") || !args.has("gt"))
    throw UsageError{"give --dataset and --root, or --left, --right and --gt"};
  if (args.has("max-scenes")) throw UsageError{"--max-scenes applies to --dataset only"};
  const std::string left = args.value("left");
  return {{std::filesystem::path(left).filename().string(), left, args.value("right"), args.value("gt"),
           args.get("mask").value_or(""), ""}};
}

// What decides the disparities beside the model's name, for the results records: a shard of
// a run with another file, precision or fp16-arithmetic choice must not reuse them.
std::string runSetup(const StereoModelChoice& c) {
  if (c.kind.name == "sgbm") return "sgbm, " + std::to_string(c.sgbmDisparities) + " disparities";
  const std::filesystem::path w(c.weights);
  return w.filename().string() + " (" + std::to_string(std::filesystem::file_size(w)) + " bytes), " +
         precisionName(c.precision) +
         (c.fp16Arithmetic ? std::string(*c.fp16Arithmetic ? ", fp16 arithmetic on" : ", fp16 arithmetic off") : "");
}

// The table, CSV and JSON of a run, and its summary line.
void report(const Args& args, const EvalRun& run, const std::string& what) {
  std::fputs(formatEvalTable(run).c_str(), stdout);
  if (auto p = args.get("csv")) writeEvalCsv(*p, run);
  if (auto p = args.get("json")) writeEvalJson(*p, run);
  std::fprintf(stderr, "eval: %s on %s, %zu scene(s)%s, %d iterations\n", run.model.c_str(), run.device.c_str(),
               run.rows.size(), what.c_str(), run.iterations);
}

int mergeResults(const Args& args) {
  for (const char* option : {"dataset", "root", "left", "right", "gt", "mask", "max-scenes", "shard", "results",
                             "plots", "weights", "model", "iters"})
    if (args.has(option))
      throw UsageError{std::string("--merge combines finished shards' results: --") + option + " does not apply"};
  const std::string dir = args.value("merge");
  report(args, mergeEvalResults(dir), " merged from " + dir);
  return 0;
}

}  // namespace

int evalCommand(int argc, char** argv) {
  Args args("eval",
            "Disparity errors (EPE, BP-0.5/1/2/3, D1) of a stereo network against ground truth, per scene and\n"
            "their mean, on all valid pixels and, where the benchmark has masks, non-occluded (noc) and\n"
            "occluded (occ) ones. Datasets: middlebury (MiddEval3 trainingF/H/Q, or MiddEval3 holding one of\n"
            "them), kitti2012, kitti2015, eth3d (two_view_training; ground truth beside the images or in\n"
            "two_view_training_gt).");
  args.option("dataset", "NAME", "middlebury, kitti2012, kitti2015 or eth3d")
      .option("root", "DIR", "the dataset's directory in its own layout")
      .option("max-scenes", "N", "only the first N scenes (by name)")
      .option("left", "L", "single-pair mode: the left image")
      .option("right", "R", "single-pair mode: the right image")
      .option("gt", "GT", "single-pair mode: ground truth, PFM (inf = invalid) or KITTI 16-bit PNG (0 = invalid)")
      .option("mask", "M", "single-pair mode: mask0nocc.png (255 non-occluded, anything else occluded)")
      .option("csv", "F.csv", "also write the table as CSV")
      .option("json", "F.json", "also write the table as JSON, with per-scene timings")
      .option("plots", "DIR", "write a panel PNG per scene: image, disparity, errors, uncertainty")
      .option("shard", "I/N",
              "only scene i of the sorted list where i mod N = I (a cluster job array's task I of N);\n"
              "needs --results")
      .option("results", "DIR",
              "keep each scene's result in DIR (scenes/, and shard-I-of-N.json once the shard is done); a scene\n"
              "already there is not run again, so a killed shard reruns over what it finished")
      .option("merge", "DIR",
              "print and write (--csv, --json) the table of every shard's results in DIR, as one run's");
  addStereoModelOptions(args);
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  if (args.has("merge")) return mergeResults(args);
  const StereoModelChoice choice = stereoModelChoice(args);
  const StereoModelKind& kind = choice.kind;
  const int iters = choice.iterations;
  const std::vector<EvalScene> scenes = scenesFromArgs(args);
  const Shard shard = args.has("shard") ? parseShard(args.value("shard")) : Shard{};
  if (args.has("shard") && !args.has("dataset")) throw UsageError{"--shard splits a --dataset's scenes"};
  if (args.has("shard") && !args.has("results")) throw UsageError{"--shard needs --results DIR, which --merge reads"};
  const std::optional<std::string> results = args.get("results");

  const std::optional<std::filesystem::path> plots = args.get("plots");
  if (plots) std::filesystem::create_directories(*plots);
  Context ctx(contextOptions(args));
  EvalRun run{args.get("dataset").value_or("pair"), kind.name, ctx.device().name, iters, {}};
  const std::unique_ptr<StereoModel> net = makeStereoModel(choice, ctx);  // compiles once per image size
  run.model = net->name();
  const EvalRunKey key{run.benchmark, run.model, runSetup(choice), iters, scenes.size()};
  size_t reused = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (!shard.owns(i)) continue;
    const EvalScene& s = scenes[i];
    if (results) {
      if (std::optional<EvalRow> done = readSceneRecord(sceneRecordPath(*results, i), key, i, s.name)) {
        run.rows.push_back(std::move(*done));
        ++reused;
        continue;
      }
    }
    const Image8 left = readImage8(s.left), right = readImage8(s.right);
    checkStereoPair(left, right);
    const GroundTruth gt = loadGroundTruth(s);
    if (gt.disparity.shape.h != left.height || gt.disparity.shape.w != left.width)
      throw Error(ErrorKind::InvalidArgument,
                  "ground truth '" + s.groundTruth + "' is " + std::to_string(gt.disparity.shape.w) + "x" +
                      std::to_string(gt.disparity.shape.h) + " but the image '" + s.left + "' is " +
                      std::to_string(left.width) + "x" + std::to_string(left.height));
    net->prepare(left.height, left.width);  // the scene's time is inference alone
    const auto t0 = std::chrono::steady_clock::now();
    StereoResult out;
    {
      ProgressBar bar("eval " + std::to_string(i + 1) + "/" + std::to_string(scenes.size()) + " " + s.name);
      out = net->run(left, right, [&](int done, int total) { bar.update(done, total); });
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    run.rows.push_back({s.name, left.width, left.height, evaluateScene(out.disparity, gt.disparity, gt.mask), ms});
    if (results) writeSceneRecord(sceneRecordPath(*results, i), key, run.device, i, run.rows.back());
    if (plots) {
      std::string file = s.name;
      std::replace(file.begin(), file.end(), '/', '_');
      writeStereoPanel((*plots / (file + ".png")).string(),
                       {left, out.disparity, gt.disparity, out.uncertainty, run.model + " on " + s.name});
    }
  }
  if (results)
    writeShardSummary(shardSummaryPath(*results, shard.index, shard.count), key, run.device, shard.index, shard.count,
                      run.rows.size() - reused, reused);
  report(args, run,
         args.has("shard") ? ", shard " + shard.str() + " (" + std::to_string(reused) + " from " + *results + ")"
                           : std::string());
  return 0;
}

}  // namespace cogstereo::cli
