// The --model names and the adapters that make each network a StereoModel.
#include "cli/stereo_model.hpp"

#include "cli/args.hpp"
#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/weights.hpp"

namespace cogstereo::cli {

namespace {

class IgevModel : public StereoModel {
 public:
  IgevModel(Context& context, const std::string& weights, int height, int width, int iterations)
      : net_(context, weights, height, width, iterations) {}
  StereoOutput run(const Image8& left, const Image8& right, const Progress& progress) override {
    return {net_.run(left, right, progress), std::nullopt};  // IGEV estimates no uncertainty
  }
  std::string name() const override { return net_.config().name; }

 private:
  IgevStereo net_;
};

class CogStereoModel : public StereoModel {
 public:
  CogStereoModel(Context& context, const std::string& weights, int height, int width, int iterations)
      : net_(context, weights, height, width, iterations) {}
  StereoOutput run(const Image8& left, const Image8& right, const Progress& progress) override {
    CogStereo::Result r = net_.run(left, right, progress);
    return {std::move(r.disparity), std::move(r.uncertainty)};
  }
  std::string name() const override { return net_.config().name; }

 private:
  CogStereo net_;
};

}  // namespace

StereoModelKind stereoModelKind(const std::optional<std::string>& name, const std::string& weights) {
  std::string model;
  if (name) {
    model = *name;
  } else {  // the network the file holds
    model = WeightStore(weights).metadataValue("family");
    if (model != "cogstereo" && model != "igev")
      throw Error(ErrorKind::InvalidArgument, "weights '" + weights + "' hold a " + model +
                                                  " model, not a stereo network (cogstereo or igev)");
  }
  if (model == "cogstereo") return {"cogstereo", true};
  if (model == "igev") return {"igev", false};
  throw UsageError{"--model must be cogstereo or igev, got '" + model + "'"};
}

void addStereoModelOptions(Args& args) {
  args.option("weights", "W.safetensors", "a converted cogstereo or igev file (weights/convert.py)", true)
      .option("model", "NAME", "the network: cogstereo or igev (default: the one the weights hold)")
      .option("iters", "N", "GRU iterations (default 32)");
}

StereoModelChoice stereoModelChoice(const Args& args) {
  const std::string weights = args.value("weights");
  return {stereoModelKind(args.get("model"), weights), weights, static_cast<int>(args.integer("iters", 32, 1, 1000))};
}

std::unique_ptr<StereoModel> makeStereoModel(const StereoModelKind& kind, Context& context, const std::string& weights,
                                             int height, int width, int iterations) {
  if (kind.name == "cogstereo") return std::make_unique<CogStereoModel>(context, weights, height, width, iterations);
  return std::make_unique<IgevModel>(context, weights, height, width, iterations);
}

}  // namespace cogstereo::cli
