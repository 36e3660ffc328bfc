// The stereo command's outputs (KITTI PNG, point cloud, timings) and the eval command, run as a
// user would: every file read back and compared, every error checked by its message.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

#include "cli_util.hpp"
#include "middlebury_tree.hpp"
#include "weights/json.hpp"
#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"

using namespace testutil;
using namespace clitest;

namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Points of a binary PLY written by writePly: x, y, z and RGB.
struct PlyPoint {
  float x, y, z;
  unsigned char rgb[3];
};
std::vector<PlyPoint> readPly(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string line;
  int64_t count = -1;
  while (std::getline(f, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) count = std::stoll(line.substr(15));
  REQUIRE(count >= 0);
  std::vector<PlyPoint> points(static_cast<size_t>(count));
  for (PlyPoint& p : points) {
    char raw[15];
    f.read(raw, 15);
    std::memcpy(&p.x, raw, 4);
    std::memcpy(&p.y, raw + 4, 4);
    std::memcpy(&p.z, raw + 8, 4);
    std::memcpy(p.rgb, raw + 12, 3);
  }
  CHECK(f.good());
  CHECK(f.peek() == EOF);
  return points;
}

// "scene,region,..." CSV rows, split.
std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::string fixed4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

// The CSV cells a metrics row must hold.
std::vector<std::string> csvRow(const std::string& scene, const std::string& region, const DisparityMetrics& m) {
  return {scene,          region,         std::to_string(m.pixels), fixed4(m.epe), fixed4(m.bad05),
          fixed4(m.bad1), fixed4(m.bad2), fixed4(m.bad3),           fixed4(m.d1)};
}

constexpr int kW = 96, kH = 64;  // the tiny IGEV's golden size

void writeScene(const fs::path& dir, int shift) { writeMiddleburyScene(dir, kW, kH, shift); }

}  // namespace

TEST_CASE("cogstereo stereo writes KITTI PNG, point cloud and timings that read back") {
  const std::string left = writePpm(kW, kH, "left.ppm"), right = writePpm(kW, kH, "right.ppm", 2);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const std::string pfm = tmp("disp.pfm").string(), kitti = tmp("disp_kitti.png").string(),
                    ply = tmp("cloud.ply").string(), json = tmp("timings.json").string(),
                    calib = tmp("calib.txt").string();
  std::ofstream(calib) << "cam0=[100 0 40; 0 100 30; 0 0 1]\ndoffs=2\nbaseline=200\n";
  const Run r = cli("stereo --left '" + left + "' --right '" + right + "' --weights '" + weights + "' --out '" + pfm +
                    "' --kitti '" + kitti + "' --ply '" + ply + "' --calib '" + calib + "' --cx 41 --json '" + json +
                    "' --iters 2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const HostTensor disp = readPfm(pfm);
  REQUIRE(disp.shape == Shape{1, 1, kH, kW});

  // KITTI: the disparity to 1/256 px, 0 where it would round to nothing.
  const HostTensor k = readKittiPng(kitti);
  REQUIRE(k.shape == disp.shape);
  for (size_t i = 0; i < disp.data.size(); ++i) {
    const double expected = std::round(disp.data[i] * 256.0);
    if (expected <= 0)
      CHECK(std::isinf(k.data[i]));
    else
      CHECK(k.data[i] == static_cast<float>(std::fmin(expected, 65535.0) / 256.0));
  }

  // PLY: one point per positive disparity, by the camera of calib.txt with --cx on top.
  const std::vector<PlyPoint> points = readPly(ply);
  const Image8 colours = readImage8(left);
  size_t next = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double d = disp.at(0, 0, y, x);
      if (!(d > 0.0)) continue;
      REQUIRE(next < points.size());
      const PlyPoint& p = points[next++];
      const double z = 100.0 * 200.0 / (d + 2.0);
      CHECK(p.z == doctest::Approx(z).epsilon(1e-5));
      CHECK(p.x == doctest::Approx((x - 41.0) * z / 100.0).epsilon(1e-5));
      CHECK(p.y == doctest::Approx((y - 30.0) * z / 100.0).epsilon(1e-5));
      const unsigned char* bgr = &colours.bgr[static_cast<size_t>((y * kW + x) * 3)];
      CHECK(p.rgb[0] == bgr[2]);
      CHECK(p.rgb[2] == bgr[0]);
    }
  CHECK(next == points.size());
  CHECK(points.size() > 0);

  // Timings: the run's facts and one stage per submission.
  const json::Value t = json::parse(slurp(json));
  CHECK(t.find("model")->string == "igev-tiny");
  CHECK(t.find("width")->integer == kW);
  CHECK(t.find("height")->integer == kH);
  CHECK(t.find("iterations")->integer == 2);
  CHECK(!t.find("device")->string.empty());
  CHECK(t.find("load_compile_ms")->number > 0.0);
  CHECK(t.find("inference_ms")->number > 0.0);
  const auto& stages = t.find("stages")->array;
  REQUIRE(stages.size() == 3);
  CHECK(stages[0].find("name")->string == "start to iteration 1");
  CHECK(stages[1].find("name")->string == "iteration 2");
  CHECK(stages[2].find("name")->string == "after iteration 2");
  double sum = 0;
  for (const auto& s : stages) sum += s.find("ms")->number;
  CHECK(sum <= t.find("inference_ms")->number + 0.01);
  CHECK(has(r.err, "stereo: igev-tiny on "));
  for (const auto& p : {left, right, weights, pfm, kitti, ply, json, calib}) fs::remove(p);
}

TEST_CASE("cogstereo stereo output options are checked before the model is built") {
  const std::string left = writePpm(kW, kH, "left.ppm");
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev"), out = tmp("d.pfm").string();
  auto run = [&](const std::string& extra) {
    return cli("stereo --left '" + left + "' --right '" + left + "' --weights '" + weights + "' " + extra);
  };
  Run r = run("");
  CHECK(r.code == 2);
  CHECK(has(r.err, "nothing to write: give --out, --kitti, --ply or --uncertainty"));
  r = run("--uncertainty u.pfm");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--uncertainty: the igev model estimates no uncertainty (cogstereo does)"));
  r = run("--ply c.ply");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--ply needs the camera: --focal F --baseline B, or --calib FILE"));
  r = run("--ply c.ply --focal 500");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--ply needs the baseline"));
  r = run("--ply c.ply --focal -5 --baseline 1");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--focal must be positive (pixels), got -5"));
  r = run("--ply c.ply --focal 500 --baseline 0");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--baseline must be positive, got 0"));
  r = run("--ply c.ply --focal abc --baseline 1");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--focal must be a number, got 'abc'"));
  r = run("--ply c.ply --calib /no/calib.txt");
  CHECK(r.code == 1);
  CHECK(has(r.err, "cannot read calibration '/no/calib.txt'"));
  r = run("--out '" + out + "' --device no-such-gpu");
  CHECK(r.code == 1);
  CHECK(has(r.err, "no device matches 'no-such-gpu'"));
  r = run("--out '" + out + "' --iters many");
  CHECK(r.code == 2);
  CHECK(has(r.err, "--iters must be an integer, got 'many'"));
  r = run("--kitti /no/dir/d.png --iters 1");
  CHECK(r.code == 1);
  CHECK(has(r.err, "cannot write '/no/dir/d.png'"));
  for (const auto& p : {left, weights}) fs::remove(p);
}

TEST_CASE("cogstereo eval on a Middlebury tree gives the metrics of the model run in-process") {
  const fs::path root = tmp("MiddEval3");
  fs::remove_all(root);
  writeScene(root / "trainingQ" / "Bicycle", 0);
  writeScene(root / "trainingQ" / "Motorcycle", 5);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const std::string csv = tmp("eval.csv").string(), json = tmp("eval.json").string();
  const fs::path plots = tmp("eval_plots");
  const Run r = cli("eval --dataset middlebury --root '" + root.string() + "' --weights '" + weights +
                    "' --iters 2 --csv '" + csv + "' --json '" + json + "' --plots '" + plots.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* scene : {"Bicycle", "Motorcycle"})
    CHECK(readImage8((plots / scene).string() + ".png").width > 2 * kW);
  fs::remove_all(plots);

  IgevStereo model(context(), weights, kH, kW, 2);
  std::vector<std::vector<std::string>> expected = {
      {"scene", "region", "pixels", "epe", "bp0.5", "bp1", "bp2", "bp3", "d1"}};
  std::vector<DisparityMetrics> all, noc, occ;
  for (const char* scene : {"Bicycle", "Motorcycle"}) {
    const fs::path dir = root / "trainingQ" / scene;
    const HostTensor disp = model.run(readImage8((dir / "im0.png").string()), readImage8((dir / "im1.png").string()));
    const SceneMetrics m = evaluateScene(disp, readGroundTruth((dir / "disp0GT.pfm").string()),
                                         readMask((dir / "mask0nocc.png").string()));
    CHECK(m.all.pixels == (kH - 1) * kW);
    CHECK(m.occluded->pixels == (kH - 1) * 4);
    expected.push_back(csvRow(scene, "all", m.all));
    expected.push_back(csvRow(scene, "noc", *m.nonOccluded));
    expected.push_back(csvRow(scene, "occ", *m.occluded));
    all.push_back(m.all);
    noc.push_back(*m.nonOccluded);
    occ.push_back(*m.occluded);
  }
  expected.push_back(csvRow("mean", "all", meanMetrics(all)));
  expected.push_back(csvRow("mean", "noc", meanMetrics(noc)));
  expected.push_back(csvRow("mean", "occ", meanMetrics(occ)));
  CHECK(readCsv(csv) == expected);

  // The printed table holds the same numbers, aligned under its header.
  std::istringstream table(r.out);
  std::string header, line;
  std::getline(table, header);
  CHECK(has(header, "EPE"));
  CHECK(has(header, "BP-0.5"));
  CHECK(has(header, "D1"));
  std::getline(table, line);
  CHECK(line.size() == header.size());
  CHECK(line.rfind("Bicycle", 0) == 0);
  CHECK(has(line, expected[1][3]));
  CHECK(has(line, expected[1][8]));
  CHECK(has(r.out, "mean"));

  // JSON: the same rows and the scenes' sizes and times.
  const json::Value j = json::parse(slurp(json));
  CHECK(j.find("dataset")->string == "middlebury");
  CHECK(j.find("model")->string == "igev-tiny");
  CHECK(j.find("iterations")->integer == 2);
  REQUIRE(j.find("scenes")->array.size() == 2);
  CHECK(j.find("scenes")->array[1].find("scene")->string == "Motorcycle");
  CHECK(j.find("scenes")->array[1].find("width")->integer == kW);
  const auto& rows = j.find("rows")->array;
  REQUIRE(rows.size() == expected.size() - 1);
  for (size_t i = 0; i < rows.size(); ++i) {
    CAPTURE(i);
    CHECK(rows[i].find("scene")->string == expected[i + 1][0]);
    CHECK(rows[i].find("pixels")->integer == std::stoll(expected[i + 1][2]));
    CHECK(fixed4(rows[i].find("epe")->number) == expected[i + 1][3]);
    CHECK(fixed4(rows[i].find("d1")->number) == expected[i + 1][8]);
  }

  fs::remove_all(root);
  for (const auto& p : {weights, csv, json}) fs::remove(p);
}

TEST_CASE("cogstereo eval on one pair with KITTI PNG ground truth gives the metrics of the model run in-process") {
  const fs::path dir = tmp("pair");
  fs::remove_all(dir);
  writeScene(dir, 0);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev"), csv = tmp("pair.csv").string();
  const std::string gt = (dir / "gt.png").string();
  writeKittiPng(gt, readGroundTruth((dir / "disp0GT.pfm").string()));
  const Run r = cli("eval --left '" + (dir / "im0.png").string() + "' --right '" + (dir / "im1.png").string() +
                    "' --gt '" + gt + "' --weights '" + weights + "' --iters 2 --csv '" + csv + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  IgevStereo model(context(), weights, kH, kW, 2);
  const HostTensor disp = model.run(readImage8((dir / "im0.png").string()), readImage8((dir / "im1.png").string()));
  const DisparityMetrics m = evaluateScene(disp, readKittiPng(gt), std::nullopt).all;
  CHECK(m.pixels == (kH - 1) * kW);
  // Without a mask there is only the all-pixels row, and the mean of one scene is that scene.
  CHECK(readCsv(csv) ==
        std::vector<std::vector<std::string>>{{"scene", "region", "pixels", "epe", "bp0.5", "bp1", "bp2", "bp3", "d1"},
                                              csvRow("im0.png", "all", m),
                                              csvRow("mean", "all", m)});
  CHECK(has(r.out, "im0.png"));
  fs::remove_all(dir);
  for (const auto& p : {weights, csv}) fs::remove(p);
}

TEST_CASE("cogstereo eval errors name the problem") {
  const fs::path root = tmp("midd_err");
  fs::remove_all(root);
  writeScene(root / "Adirondack", 0);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev"), dav2 = tinyWeights();
  const std::string w = " --weights '" + weights + "'";
  const std::string im0 = (root / "Adirondack" / "im0.png").string(), im1 = (root / "Adirondack" / "im1.png").string();
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::string smallGt = tmp("small.pfm").string(), smallImage = writePpm(40, 64, "narrow.ppm");
  writePfm(smallGt, HostTensor(Shape{1, 1, 10, 10}, 1.0f));
  for (const Case& c : std::vector<Case>{
           {w, 2, "give --dataset and --root, or --left, --right and --gt"},
           {"--dataset middlebury" + w, 2, "--dataset and --root go together"},
           {"--dataset sintel --root x" + w, 2,
            "--dataset: unknown dataset 'sintel' (middlebury, kitti2012, kitti2015, eth3d)"},
           {"--dataset middlebury --root /no/such" + w, 1, "dataset root '/no/such' is not a directory"},
           {"--dataset kitti2015 --root '" + root.string() + "'" + w, 1,
            "missing directory '" + (root / "image_2").string() + "'"},
           {"--dataset middlebury --root x --left a" + w, 2,
            "give either --dataset and --root, or --left, --right and --gt, not both"},
           {"--dataset middlebury --root '" + root.string() + "' --max-scenes 0" + w, 2,
            "--max-scenes must be between 1 and"},
           {"--left a --right b" + w, 2, "give --dataset and --root, or --left, --right and --gt"},
           {"--left '" + im0 + "' --right '" + im1 + "' --gt x.pfm --max-scenes 2" + w, 2,
            "--max-scenes applies to --dataset only"},
           {"--left /no/l.png --right '" + im1 + "' --gt '" + smallGt + "'" + w, 1,
            "cannot read image '/no/l.png': no such file"},
           {"--left '" + im0 + "' --right '" + smallImage + "' --gt '" + smallGt + "'" + w, 1,
            "left image is 96x64 but right image is 40x64; a stereo pair must have one size"},
           {"--left '" + im0 + "' --right '" + im1 + "' --gt '" + smallGt + "'" + w, 1,
            "ground truth '" + smallGt + "' is 10x10 but the image '" + im0 + "' is 96x64"},
           {"--left '" + im0 + "' --right '" + im1 + "' --gt /no/gt.pfm" + w, 1, "cannot read '/no/gt.pfm'"},
           {"--left '" + im0 + "' --right '" + im1 + "' --gt '" + im0 + "'" + w, 1, "is not a KITTI disparity PNG"},
           {"--left '" + im0 + "' --right '" + im1 + "' --gt '" + smallGt + "' --mask /no/m.png" + w, 1,
            "cannot read mask '/no/m.png'"},
           {"--dataset middlebury --root '" + root.string() + "' --weights '" + dav2 + "'", 1,
            "hold a dav2 model, not a stereo network (cogstereo, igev, raft-stereo or selective-igev)"},
           {"--dataset middlebury --root '" + root.string() + "' --model igev --weights '" + dav2 + "'", 1,
            "hold a dav2 model, not a stereo network"},
           {"--dataset middlebury --root '" + root.string() + "' --device no-such-gpu" + w, 1,
            "no device matches 'no-such-gpu'"},
           {"--dataset middlebury --root '" + root.string() + "' --model psmnet" + w, 2,
            "--model must be cogstereo, igev, raft-stereo, selective-igev or sgbm, got 'psmnet'"},
           {"--dataset middlebury --root '" + root.string() + "' --iters -1" + w, 2,
            "--iters must be between 1 and 1000, got -1"},
           {"--dataset middlebury --root '" + root.string() + "' --csv", 2, "--csv needs a value"},
           {"--dataset middlebury --root '" + root.string() + "' --frobnicate 1" + w, 2,
            "unknown option '--frobnicate' for 'eval'"},
       }) {
    CAPTURE(c.args);
    const Run r = cli("eval " + c.args);
    CHECK(r.code == c.code);
    CHECK_MESSAGE(has(r.err, c.message), r.err);
  }
  fs::remove_all(root);
  for (const auto& p : {weights, dav2, smallGt, smallImage}) fs::remove(p);
}

TEST_CASE("cogstereo stereo runs CogStereo from its weights alone and writes its uncertainty") {
  const std::string left = writePpm(kW, kH, "cog_left.ppm"), right = writePpm(kW, kH, "cog_right.ppm", 2);
  const std::string weights = tinyWeights("cogstereo-tiny_64x96", "cogstereo");
  const std::string pfm = tmp("cog_disp.pfm").string(), png = tmp("cog_disp.png").string();
  const std::string u = tmp("cog_u.pfm").string(), uPng = tmp("cog_u.png").string();
  const Run r = cli("stereo --left '" + left + "' --right '" + right + "' --weights '" + weights + "' --out '" + pfm +
                    "' --png '" + png + "' --uncertainty '" + u + "' --iters 2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(has(r.err, "stereo: cogstereo-tiny on "));
  CogStereo net(context(), weights, kH, kW, 2);
  const CogStereo::Result expected = net.run(readImage8(left), readImage8(right));
  CHECK(sameBits(readPfm(pfm), expected.disparity));
  CHECK(sameBits(readPfm(u), expected.uncertainty));
  CHECK(readImage8(png).width > kW);  // the map, then its colour bar
  CHECK(readImage8(uPng).height > kH);
  for (const auto& p : {left, right, weights, pfm, png, u, uPng}) fs::remove(p);
}

TEST_CASE("cogstereo demo runs CogStereo on a sample scene and prints its errors") {
  const fs::path scene = tmp("demo_sample") / "motorcycle";
  fs::remove_all(scene.parent_path());
  writeScene(scene, 1);
  const std::string weights = tinyWeights("cogstereo-tiny_64x96", "cogstereo");
  const std::string out = tmp("demo.png").string();
  Run r = cli("demo --sample '" + scene.string() + "' --weights '" + weights + "' --out '" + out + "' --iters 2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(has(r.out, "demo: cogstereo-tiny on "));
  CHECK(has(r.out, "motorcycle all"));
  CHECK(has(r.out, "OpenCV's StereoSGBM"));
  CHECK(r.out.find("motorcycle all") != r.out.rfind("motorcycle all"));  // a row for each
  CHECK(has(r.out, "demo: panel written to " + out));
  CHECK(readImage8(out).width > 2 * kW);  // two tiles a row
  // Without --weights: the bundled model.
  r = cli("demo --sample '" + scene.string() + "' --out '" + out + "' --iters 1");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(has(r.out, "demo: cogstereo-demo on "));
  r = cli("demo --sample '" + (scene.parent_path() / "missing").string() + "'");
  CHECK(r.code == 1);
  CHECK(has(r.err, "im0.png'; scripts/demo.sh lays it out with weights/tools/sample_motorcycle.py"));
  fs::remove_all(scene.parent_path());
  for (const auto& p : {weights, out}) fs::remove(p);
}
