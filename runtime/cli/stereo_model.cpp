// The --model names and the adapters that make each network a StereoModel.
#include "cli/stereo_model.hpp"

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/weights.hpp"
#include "runner/runner_checks.hpp"

namespace cogstereo::cli {

namespace {

class NetworkModel : public StereoModel {
 public:
  NetworkModel(Context& context, const std::string& weights, const RunnerOptions& options)
      : runner_(context, weights, options) {}
  StereoResult run(const Image8& left, const Image8& right, const Progress& progress) override {
    return runner_.run(left, right, progress);
  }
  void prepare(int height, int width) override { runner_.prepare(height, width); }
  std::string name() const override { return runner_.name(); }
  const std::string& family() const { return runner_.family(); }

 private:
  StereoRunner runner_;
};

// The classical baseline on the CPU, so that eval scores it with the networks' metrics.
class SgbmModel : public StereoModel {
 public:
  explicit SgbmModel(int numDisparities) { options_.numDisparities = numDisparities; }
  StereoResult run(const Image8& left, const Image8& right, const Progress& progress) override {
    StereoResult out{sgbmDisparity(left, right, options_), std::nullopt};
    progress(1, 1);
    return out;
  }
  void prepare(int, int) override {}  // nothing to compile
  std::string name() const override { return "sgbm"; }

 private:
  SgbmOptions options_;
};

}  // namespace

StereoModelKind stereoModelKind(const std::optional<std::string>& name, const std::string& weights) {
  std::string model;
  if (name) {
    model = *name;
  } else if (weights.empty()) {
    throw UsageError{"--weights is required (or --model sgbm, which needs none)"};
  } else {  // the network the file holds
    model = WeightStore(weights).metadataValue("family");
    detail::checkStereoFamily(weights, model);
  }
  if (model == "cogstereo") return {"cogstereo", true};
  if (model == "igev") return {"igev", false};
  if (model == "raft-stereo") return {"raft-stereo", false};
  if (model == "selective-igev") return {"selective-igev", false};
  if (model == "sgbm") return {"sgbm", false};
  throw UsageError{"--model must be cogstereo, igev, raft-stereo, selective-igev or sgbm, got '" + model + "'"};
}

void addStereoModelOptions(Args& args) {
  args.option("weights", "W.safetensors", "a converted stereo network's file (weights/convert.py)")
      .option("model", "NAME",
              "cogstereo, igev, raft-stereo or selective-igev (default: the one the weights hold),\n"
              "or sgbm: OpenCV's StereoSGBM, the classical baseline, on the CPU and without weights")
      .option("iters", "N", "GRU iterations (default 32)")
      .option("sgbm-disparities", "N", "--model sgbm: disparities searched, a multiple of 16 (default 64)");
  addPrecisionOption(args);
}

StereoModelChoice stereoModelChoice(const Args& args) {
  const std::string weights = args.get("weights").value_or("");
  StereoModelChoice choice{stereoModelKind(args.get("model"), weights), weights,
                           static_cast<int>(args.integer("iters", 32, 1, 1000))};
  const bool sgbm = choice.kind.name == "sgbm";
  if (sgbm && !weights.empty()) throw UsageError{"--model sgbm takes no --weights"};
  if (!sgbm && weights.empty()) throw UsageError{"--weights is required for --model " + choice.kind.name};
  if (!sgbm && args.has("sgbm-disparities")) throw UsageError{"--sgbm-disparities applies to --model sgbm only"};
  if (sgbm && args.has("precision")) throw UsageError{"--precision applies to the networks, not --model sgbm"};
  choice.precision = precisionOption(args);
  choice.fp16Arithmetic = fp16ArithmeticOption(args);
  choice.sgbmDisparities = static_cast<int>(args.integer("sgbm-disparities", 64, 16, 1 << 14));
  if (choice.sgbmDisparities % 16)
    throw UsageError{"--sgbm-disparities must be a multiple of 16, got " + std::to_string(choice.sgbmDisparities)};
  return choice;
}

std::unique_ptr<StereoModel> makeStereoModel(const StereoModelChoice& choice, Context& context, int keepSizes) {
  if (choice.kind.name == "sgbm") return std::make_unique<SgbmModel>(choice.sgbmDisparities);
  RunnerOptions options;
  options.iterations = choice.iterations;
  options.precision = choice.precision;
  options.fp16Arithmetic = choice.fp16Arithmetic;
  options.maxCompiledSizes = keepSizes;
  auto model = std::make_unique<NetworkModel>(context, choice.weights, options);
  if (model->family() != choice.kind.name)
    throw Error(ErrorKind::InvalidArgument, "--model " + choice.kind.name + ", but weights '" + choice.weights +
                                                "' hold the " + model->family() + " model '" + model->name() + "'");
  return model;
}

}  // namespace cogstereo::cli
