// The golden files of weights/make_goldens.py: they load through the validating WeightStore,
// carry what the model tests of the next issues key on, and the C++ seeded-weight generator
// reproduces the Python one bit for bit, so goldens need not ship weights. One golden runs the
// bundled demo weights instead (metadata weights = "bundled") and holds only outputs.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "cogstereo/weights.hpp"
#include "weights/json.hpp"

namespace fs = std::filesystem;
using namespace cogstereo;

namespace {

std::vector<ExpectedWeight> weightKeys(const WeightStore& golden) {
  const json::Value keys = json::parse(golden.metadataValue("weight_keys"));
  std::vector<ExpectedWeight> out;
  for (const json::Value& entry : keys.array) {
    ExpectedWeight e{entry.array.at(0).string, {}};
    for (const json::Value& d : entry.array.at(1).array) e.shape.push_back(d.integer);
    out.push_back(std::move(e));
  }
  return out;
}

bool runsBundledWeights(const WeightStore& golden) { return golden.metadataValue("weights") == "bundled"; }

std::vector<fs::path> goldenFiles() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(COGSTEREO_TEST_DATA))
    if (e.path().extension() == ".safetensors") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("every golden file loads, and its seeded weights regenerate bit for bit in C++") {
  const auto files = goldenFiles();
  REQUIRE(files.size() >= 5);
  for (const fs::path& file : files) {
    CAPTURE(file.string());
    WeightStore golden(file.string());
    if (runsBundledWeights(golden)) {
      CHECK(golden.metadataValue("weights_file") == "weights/bundled/cogstereo-demo.safetensors");
      continue;
    }
    CHECK(golden.metadataValue("weights") == "seeded-v1");
    const uint64_t seed = std::stoull(golden.metadataValue("seed"));
    CHECK(json::parse(golden.metadataValue("config")).type == json::Value::Type::Object);
    const auto keys = weightKeys(golden);
    REQUIRE(!keys.empty());
    int checked = 0;
    for (const WeightInfo& t : golden.tensors()) {
      if (t.name.rfind("check.", 0) != 0) continue;
      const std::string key = t.name.substr(6);
      const std::vector<float> python = golden.floats(t.name, t.shape);
      const std::vector<float> cpp = cogstereo::seededTensor(seed, key, t.shape);
      CHECK_MESSAGE(std::memcmp(python.data(), cpp.data(), cpp.size() * 4) == 0, key);
      ++checked;
    }
    CHECK(checked == 3);

    // The full weight set, written by C++, passes the loader's model validation.
    const std::string weights =
        (fs::temp_directory_path() / ("cogstereo_seeded_" + std::to_string(::getpid()))).string();
    cogstereo::writeSeededWeights(weights, seed, keys, {{"model", golden.metadataValue("model")}});
    WeightStore store(weights);
    CHECK(store.validate(keys).empty());
    fs::remove(weights);
  }
}

TEST_CASE("goldens carry the stages the model tests compare") {
  const std::map<std::string, std::vector<std::string>> required = {
      {"igev",
       {"input.left", "input.right", "stage.features_left.0", "stage.match_left", "stage.gwc_volume",
        "stage.geo_volume", "stage.cost_logits", "stage.init_disp", "stage.disp_iter_0", "stage.disp_iter_1",
        "stage.disp_iter_2", "stage.disp_up"}},
      {"dav2",
       {"input.image_bgr", "input.dav2", "stage.pos_embed", "stage.dpt_path_1", "stage.depth", "stage.depth_resized"}},
      {"cogstereo",
       {"input.left", "input.dav2", "stage.uncertainty", "stage.f_sc", "stage.anchors", "stage.disp_iter_2",
        "stage.disp_up"}},
      {"bundled", {"input.left", "input.right", "input.dav2", "stage.init_disp", "stage.uncertainty", "stage.disp_up"}},
      // References ahead of the runtime (docs/models.md §8): what its tests will compare.
      {"raft",
       {"input.left", "input.right", "stage.fmap_left", "stage.all_pairs_corr", "stage.corr_0", "stage.disp_iter_0",
        "stage.disp_iter_2", "stage.up_mask", "stage.disp_up"}},
      {"selective",
       {"input.left", "input.right", "stage.geo_volume", "stage.init_disp", "stage.context.0.0", "stage.context.0.1",
        "stage.disp_iter_2", "stage.mask_feat", "stage.disp_up"}},
  };
  for (const fs::path& file : goldenFiles()) {
    CAPTURE(file.string());
    WeightStore golden(file.string());
    const std::string model = golden.metadataValue("model");
    const std::string family = runsBundledWeights(golden) ? "bundled" : model.substr(0, model.find('-'));
    REQUIRE(required.count(family));
    for (const std::string& name : required.at(family)) CHECK_MESSAGE(golden.find(name) != nullptr, name);
  }
}
