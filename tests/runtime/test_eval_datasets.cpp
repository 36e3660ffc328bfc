// The benchmark readers on small dataset trees built here in each layout (no network runs).
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"

using namespace cogstereo;
using testutil::errorOf;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 8, kH = 6;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("cogstereo_ds_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void image(const fs::path& p) {
  fs::create_directories(p.parent_path());
  REQUIRE(cv::imwrite(p.string(), cv::Mat(kH, kW, CV_8UC3, cv::Scalar(10, 20, 30))));
}

// Ground truth d = x + 1 everywhere but row 0, which has none.
HostTensor groundTruthMap() {
  HostTensor d(Shape{1, 1, kH, kW});
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      d.at(0, 0, y, x) = y == 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(x + 1);
  return d;
}

void pfm(const fs::path& p) {
  fs::create_directories(p.parent_path());
  writePfm(p.string(), groundTruthMap());
}

// KITTI: all pixels but row 0 (disp_occ); the non-occluded ones also drop column 0 (disp_noc).
void kittiGt(const fs::path& p, bool nonOccluded) {
  fs::create_directories(p.parent_path());
  HostTensor d = groundTruthMap();
  if (nonOccluded)
    for (int y = 0; y < kH; ++y) d.at(0, 0, y, 0) = std::numeric_limits<float>::infinity();
  writeKittiPng(p.string(), d);
}

// mask0nocc: column 0 occluded, the last column invalid, the rest non-occluded.
void mask(const fs::path& p) {
  cv::Mat m(kH, kW, CV_8UC1, cv::Scalar(255));
  m.col(0).setTo(128);
  m.col(kW - 1).setTo(0);
  REQUIRE(cv::imwrite(p.string(), m));
}

void middleburyScene(const fs::path& dir) {
  image(dir / "im0.png");
  image(dir / "im1.png");
  pfm(dir / "disp0GT.pfm");
  mask(dir / "mask0nocc.png");
  std::ofstream(dir / "calib.txt") << "cam0=[100 0 4; 0 100 3; 0 0 1]\ndoffs=0\nbaseline=10\nndisp=16\n";
}

void kittiFrame(const fs::path& root, const std::string& frame, const char* l, const char* r, const char* all,
                const char* noc) {
  image(root / l / (frame + "_10.png"));
  image(root / l / (frame + "_11.png"));  // the next frame of the sequence: not a scene
  image(root / r / (frame + "_10.png"));
  kittiGt(root / all / (frame + "_10.png"), false);
  kittiGt(root / noc / (frame + "_10.png"), true);
}

}  // namespace

TEST_CASE("middlebury: scenes of a training split, given as the split or as MiddEval3 holding one") {
  TempDir t("midd");
  middleburyScene(t.path / "trainingQ" / "Motorcycle");
  middleburyScene(t.path / "trainingQ" / "Adirondack");
  fs::create_directories(t.path / "trainingQ" / "notes");  // no im0.png: not a scene
  for (const fs::path& root : {t.path, t.path / "trainingQ"}) {
    CAPTURE(root);
    const auto scenes = findScenes(Benchmark::Middlebury, root.string());
    REQUIRE(scenes.size() == 2);
    CHECK(scenes[0].name == "Adirondack");  // sorted by name
    CHECK(scenes[1].name == "Motorcycle");
    CHECK(scenes[1].left == (t.path / "trainingQ" / "Motorcycle" / "im0.png").string());
    CHECK(scenes[1].right == (t.path / "trainingQ" / "Motorcycle" / "im1.png").string());
    CHECK(scenes[1].groundTruth == (t.path / "trainingQ" / "Motorcycle" / "disp0GT.pfm").string());
    CHECK(scenes[1].mask == (t.path / "trainingQ" / "Motorcycle" / "mask0nocc.png").string());
  }
  const GroundTruth gt = loadGroundTruth(findScenes(Benchmark::Middlebury, t.path.string())[0]);
  CHECK(std::isinf(gt.disparity.at(0, 0, 0, 3)));
  CHECK(gt.disparity.at(0, 0, 2, 3) == 4.0f);
  REQUIRE(gt.mask);
  CHECK(gt.mask->at(0, 0, 1, 0) == kMaskOccluded);
  CHECK(gt.mask->at(0, 0, 1, 1) == kMaskNonOccluded);
  CHECK(gt.mask->at(0, 0, 1, kW - 1) == kMaskInvalid);
  // Scoring the ground truth itself: no error; 5 rows with ground truth, 6 non-occluded columns
  // (a 0 in the mask where there is ground truth counts as occluded, as ETH3D's masks mean it).
  const SceneMetrics m = evaluateScene(gt.disparity, gt.disparity, gt.mask);
  CHECK(m.all.pixels == 5 * kW);
  CHECK(m.nonOccluded->pixels == 5 * 6);
  CHECK(m.occluded->pixels == 5 * 2);
  CHECK(m.all.epe == 0.0);

  fs::create_directories(t.path / "trainingH");
  CHECK(errorOf([&] {
          findScenes(Benchmark::Middlebury, t.path.string());
        }).find("holds several splits (trainingH, trainingQ, ...); give one of them as --root") != std::string::npos);
  CHECK(errorOf([&] {
          findScenes(Benchmark::Middlebury, (t.path / "trainingQ" / "Motorcycle").string());
        }).find("is one scene; --root takes the directory that holds the scenes") != std::string::npos);
  CHECK(errorOf([&] {
          findScenes(Benchmark::Middlebury, (t.path / "trainingH").string());
        }).find("no middlebury scenes under") != std::string::npos);
  fs::remove(t.path / "trainingQ" / "Motorcycle" / "disp0GT.pfm");
  CHECK(errorOf([&] { findScenes(Benchmark::Middlebury, (t.path / "trainingQ").string()); }) ==
        "missing ground truth '" + (t.path / "trainingQ" / "Motorcycle" / "disp0GT.pfm").string() + "'");
}

TEST_CASE("eth3d: ground truth beside the images or in two_view_training_gt") {
  TempDir t("eth3d");
  const fs::path images = t.path / "two_view_training", gts = t.path / "two_view_training_gt";
  image(images / "delivery_area_1l" / "im0.png");
  image(images / "delivery_area_1l" / "im1.png");
  pfm(gts / "delivery_area_1l" / "disp0GT.pfm");
  mask(gts / "delivery_area_1l" / "mask0nocc.png");
  middleburyScene(images / "electro_1l");
  for (const std::string& root : {images.string(), images.string() + "/"}) {
    const auto scenes = findScenes(Benchmark::Eth3d, root);
    REQUIRE(scenes.size() == 2);
    CHECK(scenes[0].name == "delivery_area_1l");
    CHECK(scenes[0].groundTruth == (gts / "delivery_area_1l" / "disp0GT.pfm").string());
    CHECK(scenes[0].mask == (gts / "delivery_area_1l" / "mask0nocc.png").string());
    CHECK(scenes[1].groundTruth == (images / "electro_1l" / "disp0GT.pfm").string());
  }
  fs::remove(images / "electro_1l" / "im1.png");
  CHECK(errorOf([&] { findScenes(Benchmark::Eth3d, images.string()); }) ==
        "missing right image '" + (images / "electro_1l" / "im1.png").string() + "'");
}

TEST_CASE("kitti2012 and kitti2015: frames _10 with all and non-occluded ground truth") {
  struct Layout {
    Benchmark benchmark;
    const char *left, *right, *all, *noc;
  };
  for (const Layout& l : {Layout{Benchmark::Kitti2012, "colored_0", "colored_1", "disp_occ", "disp_noc"},
                          Layout{Benchmark::Kitti2015, "image_2", "image_3", "disp_occ_0", "disp_noc_0"}}) {
    CAPTURE(benchmarkName(l.benchmark));
    TempDir t(benchmarkName(l.benchmark));
    kittiFrame(t.path, "000001", l.left, l.right, l.all, l.noc);
    kittiFrame(t.path, "000000", l.left, l.right, l.all, l.noc);
    const auto scenes = findScenes(l.benchmark, t.path.string());
    REQUIRE(scenes.size() == 2);
    CHECK(scenes[0].name == "000000");
    CHECK(scenes[0].left == (t.path / l.left / "000000_10.png").string());
    CHECK(scenes[0].right == (t.path / l.right / "000000_10.png").string());
    CHECK(scenes[0].groundTruth == (t.path / l.all / "000000_10.png").string());
    CHECK(scenes[0].nonOccludedGt == (t.path / l.noc / "000000_10.png").string());
    const GroundTruth gt = loadGroundTruth(scenes[0]);
    CHECK(gt.disparity.at(0, 0, 3, 2) == 3.0f);
    CHECK(std::isinf(gt.disparity.at(0, 0, 0, 2)));
    REQUIRE(gt.mask);
    CHECK(gt.mask->at(0, 0, 3, 2) == kMaskNonOccluded);
    CHECK(gt.mask->at(0, 0, 3, 0) == kMaskOccluded);  // in disp_occ, not in disp_noc
    CHECK(gt.mask->at(0, 0, 0, 2) == kMaskInvalid);
    const SceneMetrics m = evaluateScene(gt.disparity, gt.disparity, gt.mask);
    CHECK(m.all.pixels == 5 * kW);
    CHECK(m.nonOccluded->pixels == 5 * (kW - 1));
    CHECK(m.occluded->pixels == 5);
    fs::remove(t.path / l.all / "000001_10.png");
    CHECK(errorOf([&] { findScenes(l.benchmark, t.path.string()); }) ==
          "missing ground truth '" + (t.path / l.all / "000001_10.png").string() + "'");
  }
  TempDir empty("kitti_empty");
  CHECK(errorOf([&] { findScenes(Benchmark::Kitti2015, empty.path.string()); }) ==
        "missing directory '" + (empty.path / "image_2").string() + "'");
}

TEST_CASE("dataset names, roots and ground-truth files are checked with clear errors") {
  CHECK(parseBenchmark("kitti2015") == Benchmark::Kitti2015);
  CHECK(errorOf([] { parseBenchmark("sintel"); }) ==
        "unknown dataset 'sintel' (middlebury, kitti2012, kitti2015, eth3d)");
  CHECK(errorOf([] { findScenes(Benchmark::Middlebury, "/no/such/dir"); }) ==
        "dataset root '/no/such/dir' is not a directory");
  CHECK(errorOf([] { readGroundTruth("gt.npy"); }) == "ground truth 'gt.npy': expected a .pfm or a KITTI 16-bit .png");
  TempDir t("gt");
  const fs::path badMask = t.path / "mask.png";
  REQUIRE(cv::imwrite(badMask.string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(7))));
  CHECK(errorOf([&] { readMask(badMask.string()); }) ==
        "mask '" + badMask.string() + "' holds 7 at (0, 0); expected 0, 128 or 255");
  EvalScene s{"s", "", "", (t.path / "gt.pfm").string(), badMask.string(), ""};
  pfm(t.path / "gt.pfm");
  REQUIRE(cv::imwrite(badMask.string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(255))));
  CHECK(errorOf([&] { loadGroundTruth(s); }) ==
        "'" + badMask.string() + "' is 2x2 but the ground truth '" + s.groundTruth + "' is 8x6");
}
