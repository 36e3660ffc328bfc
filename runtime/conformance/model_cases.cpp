// The model goldens of tests/data as conformance cases: each network the PyTorch reference
// (weights/reference/) ran on seeded weights, or the bundled demo weights, run on the device
// and held to the same bounds as the model tests (tests/models/): the final disparity within
// 1e-3 px, other stages within a fraction of their range. Each golden gives a "golden" case per
// device profile and a "reproducible" case: two runs with the same bits (the runner adds a
// second lavapipe thread count).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "cogstereo/weights.hpp"
#include "conformance/cases.hpp"

namespace cogstereo::conformance {

namespace fs = std::filesystem;

namespace {

// One output checked against a golden stage: within relOfRange of the stage's max |value|, or
// within absolute (pixels) when relOfRange is 0.
struct StageCheck {
  std::string output, stage;
  double relOfRange = 0.0, absolute = 0.0;
};

struct GoldenModel {
  std::string golden;  // file stem, "igev_64x96"
  std::string family;  // "dav2", "igev", "selective-igev", "raft-stereo", "cogstereo", or "bundled" (the demo weights)
};

Shape shapeOf(const std::vector<int64_t>& s) {
  if (s.size() != 4) throw Error(ErrorKind::InvalidArgument, "a golden input is not 4-D: " + shapeString(s));
  return Shape{s[0], s[1], s[2], s[3]};
}

HostTensor goldenImage(const WeightStore& g, const std::string& name) {
  const WeightInfo* info = g.find(name);
  if (!info) throw Error(ErrorKind::InvalidArgument, "golden '" + g.path() + "' has no tensor '" + name + "'");
  return g.hostTensor(name, info->shape, shapeOf(info->shape));
}

// A stage of any rank, flat: outputs are compared with it element for element, in order.
HostTensor goldenStage(const WeightStore& g, const std::string& name) {
  const WeightInfo* info = g.find(name);
  if (!info) throw Error(ErrorKind::InvalidArgument, "golden '" + g.path() + "' has no stage '" + name + "'");
  return g.hostTensor(name, info->shape, Shape{1, 1, 1, info->numel()});
}

// Seeded weights rebuilt from a golden's key list into a temporary file, removed with this.
struct SeededWeights {
  std::string path;
  SeededWeights(const WeightStore& golden, const std::string& family)
      : path((fs::temp_directory_path() /
              ("cogstereo_conformance_" + std::to_string(::getpid()) + "_" + fs::path(golden.path()).stem().string()))
                 .string()) {
    writeSeededWeightsOfGolden(path, std::stoull(golden.metadataValue("seed")), golden, family);
  }
  ~SeededWeights() { fs::remove(path); }
  SeededWeights(const SeededWeights&) = delete;
  SeededWeights& operator=(const SeededWeights&) = delete;
};

struct Prepared {
  Graph graph;
  std::map<std::string, HostTensor> inputs;
  std::vector<StageCheck> checks;
};

Prepared prepare(const WeightStore& ref, const WeightStore& weights, const std::string& family) {
  Prepared p;
  if (family == "dav2") {
    const Dav2Config cfg = Dav2Config::fromWeights(weights);
    const HostTensor in = goldenImage(ref, "input.dav2");
    const WeightInfo* raw = ref.find("input.image_bgr");
    if (!raw) throw Error(ErrorKind::InvalidArgument, "golden '" + ref.path() + "' has no input.image_bgr");
    p.graph = buildDav2Graph(weights, cfg, in.shape.h, in.shape.w, raw->shape.at(0), raw->shape.at(1), true);
    p.inputs = {{"image", in}};
    p.checks = {{"depth_network", "stage.depth", 1e-4}, {"depth", "stage.depth_resized", 1e-4}};
    return p;
  }
  const int iters = std::stoi(ref.metadataValue("iters"));
  const HostTensor left = goldenImage(ref, "input.left"), right = goldenImage(ref, "input.right");
  p.inputs = {{"left", igevNormalize(left)}, {"right", igevNormalize(right)}};
  if (family == "igev" || family == "selective-igev") {
    p.graph = buildIgevGraph(weights, IgevConfig::fromWeights(weights), left.shape.h, left.shape.w,
                             {.iterations = iters, .stages = true});
    p.checks = {{"init_disp", "stage.init_disp", 1e-5}, {"disparity", "stage.disp_up", 0.0, 1e-3}};
    return p;
  }
  if (family == "raft-stereo") {
    p.graph = buildRaftStereoGraph(weights, RaftStereoConfig::fromWeights(weights), left.shape.h, left.shape.w,
                                   {.iterations = iters, .stages = true});
    p.checks = {{"disp_iter_0", "stage.disp_iter_0", 1e-4}, {"disparity", "stage.disp_up", 0.0, 1e-3}};
    return p;
  }
  const HostTensor dav2 = goldenImage(ref, "input.dav2");
  p.inputs["dav2"] = dav2;
  const CogStereoConfig cfg = CogStereoConfig::fromWeights(weights);
  p.graph = buildCogStereoGraph(weights, cfg, left.shape.h, left.shape.w, dav2.shape.h, dav2.shape.w,
                                {.iterations = iters, .stages = true});
  // RAFT-Stereo has no initial disparity: its first iteration's stands in.
  const bool raft = std::holds_alternative<RaftStereoConfig>(cfg.base);
  p.checks = {
      raft ? StageCheck{"disp_iter_0", "stage.disp_iter_0", 1e-4} : StageCheck{"init_disp", "stage.init_disp", 1e-4},
      {"uncertainty_04", "stage.uncertainty", 1e-4},
      {"disparity", "stage.disp_up", 0.0, 1e-3}};
  return p;
}

// The compared outputs, and each one's errors against its golden stage.
CaseOutcome checkAgainstGolden(const WeightStore& ref, const Prepared& p, std::map<std::string, HostTensor> got) {
  CaseOutcome o;
  std::map<std::string, HostTensor> compared;
  for (const StageCheck& c : p.checks) {
    const HostTensor want = goldenStage(ref, c.stage);
    HostTensor ours = got.at(c.output);
    if (ours.data.size() != want.data.size()) {
      o.status = Status::Fail;
      o.detail += c.output + ": shape " + ours.shape.str() + ", the golden's " + want.shape.str() + "; ";
      continue;
    }
    ours.shape = want.shape;  // the same elements in the same order, whatever the ranks
    double range = 0.0;
    for (float v : want.data) range = std::max(range, static_cast<double>(std::fabs(v)));
    const double atol = c.relOfRange > 0.0 ? c.relOfRange * range : c.absolute;
    const check::Comparison cmp = check::compare(ours, want, {atol, 0.0});
    o.errors.maxAbs = std::max(o.errors.maxAbs, cmp.maxAbs);
    o.errors.maxRel = std::max(o.errors.maxRel, cmp.maxRel);
    o.errors.maxUlp = std::max(o.errors.maxUlp, cmp.maxUlp);
    if (cmp.violations != 0) {
      o.status = Status::Fail;
      o.detail += c.output + " outside " + std::to_string(atol) + " of the golden: " + cmp.str() + "; ";
    }
    compared[c.output] = std::move(ours);
  }
  o.hash = check::outputHash(compared);
  return o;
}

CaseOutcome runModel(Context& context, const GoldenModel& m, const std::string& goldenPath,
                     const std::string& bundledWeights, DeviceProfile profile, bool twice,
                     const check::Tamper& tamper) {
  const WeightStore ref(goldenPath);
  std::optional<SeededWeights> seeded;
  if (m.family != "bundled") seeded.emplace(ref, m.family);
  const WeightStore weights(seeded ? seeded->path : bundledWeights);
  const std::string family = m.family == "bundled" ? "cogstereo" : m.family;
  const Prepared p = prepare(ref, weights, family);
  CompileOptions options;
  options.poisonMemory = true;
  options.deviceProfile = profile;
  Executor exec(context, p.graph, options);
  auto first = exec.run(p.inputs);
  if (tamper) tamper(first);
  CaseOutcome o = checkAgainstGolden(ref, p, first);
  if (!twice) return o;
  // Reproducible: the second run's bits are the first's, output by output.
  CaseOutcome r;
  r.hash = o.hash;
  const auto second = exec.run(p.inputs);
  int differing = 0;
  std::string named;
  for (const auto& [name, t] : second)
    if (!check::sameBits(t, first.at(name)) && ++differing <= 3)
      named += (named.empty() ? "" : ", ") + name + " (" + std::to_string(check::mismatches(t, first.at(name))) +
               " elements)";
  if (differing > 0) {
    r.status = Status::Fail;
    r.detail = "the second run's bits differ in " + std::to_string(differing) + " of " + std::to_string(second.size()) +
               " outputs: " + named + (differing > 3 ? ", ..." : "");
  }
  return r;
}

CaseOutcome guarded(const std::function<CaseOutcome()>& f) {
  try {
    return f();
  } catch (const Error& e) {
    CaseOutcome o;
    o.status = e.kind() == ErrorKind::Unsupported ? Status::Skip : Status::Fail;
    o.detail = std::string(e.kind() == ErrorKind::Unsupported ? "" : "the run failed: ") + e.what();
    return o;
  } catch (const std::exception& e) {  // a golden without the metadata it should carry
    CaseOutcome o;
    o.status = Status::Fail;
    o.detail = std::string("the run failed: ") + e.what();
    return o;
  }
}

std::vector<fs::path> goldenFiles(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw Error(ErrorKind::Io, "the model goldens' directory '" + dir +
                                   "' does not exist (tests/data of the source tree; pass --data DIR)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".safetensors") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(ErrorKind::Io, "no .safetensors goldens in '" + dir + "'");
  return files;
}

// The networks the runtime builds: a golden of a network whose reference came first becomes
// cases when the runtime builds it.
bool runtimeBuilds(const std::string& family) {
  return family == "igev" || family == "selective-igev" || family == "dav2" || family == "raft-stereo" ||
         family == "cogstereo" || family == "bundled";
}

// A golden's family: the metadata "family" its seeded weights get, "bundled" for the demo's.
std::string goldenFamily(const WeightStore& golden) {
  if (golden.metadataValue("weights") == "bundled") return "bundled";
  const std::string model = golden.metadataValue("model");
  for (const char* family : {"raft-stereo", "selective-igev"})
    if (model.rfind(family, 0) == 0) return family;
  return model.substr(0, model.find('-'));
}

// The tiny goldens (a few layers each) and the demo's: the --quick models.
bool quickGolden(const std::string& golden) {
  return golden.find("tiny") != std::string::npos || golden.find("bundled") != std::string::npos;
}

}  // namespace

void addModelCases(std::vector<ConformanceCase>& out, const CaseSource& source) {
  for (const fs::path& file : goldenFiles(source.goldenDir)) {
    const WeightStore golden(file.string());
    GoldenModel m{file.stem().string(), goldenFamily(golden)};
    if (!runtimeBuilds(m.family)) continue;
    const std::string path = file.string(), bundled = source.bundledWeights;
    const auto add = [&](const std::string& check, CheckKind kind, DeviceProfile profile, const char* profileName,
                         bool quick) {
      ConformanceCase c;
      c.family = "models";
      c.name = "models." + slug(m.golden) + "." + check + "." + profileName;
      c.kind = kind;
      c.quick = quick;
      c.timeoutScale = 10.0;
      const bool twice = kind == CheckKind::Reproducible;
      c.run = [=](Context& context, const check::Tamper& tamper) {
        return guarded([&] { return runModel(context, m, path, bundled, profile, twice, tamper); });
      };
      out.push_back(std::move(c));
    };
    const bool quick = quickGolden(m.golden);
    add("golden", CheckKind::Tolerance, DeviceProfile::None, "none", quick);
    add("golden", CheckKind::Tolerance, DeviceProfile::Desktop, "desktop", false);
    add("golden", CheckKind::Tolerance, DeviceProfile::Mobile, "mobile", false);
    add("reproducible", CheckKind::Reproducible, DeviceProfile::None, "none", quick);
  }
}

}  // namespace cogstereo::conformance
