// The --model names and the adapters that make each network a StereoModel.
#include "cli/stereo_model.hpp"

#include "cli/args.hpp"
#include "cogstereo/igev.hpp"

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

}  // namespace

StereoModelKind stereoModelKind(const std::string& name) {
  if (name == "igev") return {"igev", false};
  throw UsageError{"--model must be igev, got '" + name + "' (CogStereo comes later)"};
}

std::unique_ptr<StereoModel> makeStereoModel(const StereoModelKind& kind, Context& context, const std::string& weights,
                                             int height, int width, int iterations) {
  if (kind.name == "igev") return std::make_unique<IgevModel>(context, weights, height, width, iterations);
  throw UsageError{"--model must be igev, got '" + kind.name + "'"};
}

}  // namespace cogstereo::cli
