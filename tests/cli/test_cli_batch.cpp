// cogstereo stereo in batch mode: the pairs of two folders or a list file, one output of each
// kind per pair, the same bits as one pair at a time, and errors that name the file or line.
#include <doctest/doctest.h>

#include <fstream>

#include "cli_util.hpp"
#include "cogstereo/disparity_png.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/io.hpp"
#include "test_util.hpp"

using namespace testutil;
using namespace clitest;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

}  // namespace

TEST_CASE("cogstereo stereo runs every pair of two folders, compiling once per image size") {
  const fs::path root = tmp("batch_dirs");
  fs::remove_all(root);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  for (const char* name : {"a", "b"}) {
    writePpm(70, 48, "batch_dirs/L/" + std::string(name) + ".ppm", name[0]);
    writePpm(70, 48, "batch_dirs/R/" + std::string(name) + ".ppm", name[0] + 3);
  }
  writePpm(64, 40, "batch_dirs/L/c.ppm", 1);  // another size
  writePpm(64, 40, "batch_dirs/R/c.ppm", 4);
  writeText(root / "L" / "notes.txt", "not an image: skipped");
  const fs::path out = root / "out";
  const Run r = cli("stereo --left-dir '" + (root / "L").string() + "' --right-dir '" + (root / "R").string() +
                    "' --weights '" + weights + "' --iters 2 --out '" + out.string() + "' --png '" + out.string() +
                    "' --kitti '" + out.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(contains(r.err, "stereo: igev-tiny on "));
  CHECK(contains(r.err, "3 pairs of 2 image size(s), 2 iterations"));
  IgevStereo big(context(), weights, 48, 70, 2), small(context(), weights, 40, 64, 2);
  for (const char* name : {"a", "b", "c"}) {
    const Image8 left = readImage8((root / "L" / (std::string(name) + ".ppm")).string());
    const Image8 right = readImage8((root / "R" / (std::string(name) + ".ppm")).string());
    IgevStereo& model = left.height == 48 ? big : small;
    const HostTensor expected = model.run(left, right);
    CHECK(sameBits(readPfm((out / (std::string(name) + ".pfm")).string()), expected));
    CHECK(readImage8((out / (std::string(name) + ".png")).string()).width > left.width);
    CHECK(readKittiPng((out / (std::string(name) + "_kitti.png")).string()).shape == expected.shape);
  }
  CHECK_FALSE(fs::exists(out / "notes.pfm"));
  fs::remove_all(root);
  fs::remove(weights);
}

TEST_CASE("cogstereo stereo runs a list file's pairs and names outputs by their folders") {
  const fs::path root = tmp("batch_list");
  fs::remove_all(root);
  const std::string weights = tinyWeights("cogstereo-tiny_64x96", "cogstereo");
  for (const char* scene : {"Adirondack", "Motorcycle"}) {
    writePpm(70, 48, "batch_list/" + std::string(scene) + "/im0.ppm", scene[0]);
    writePpm(70, 48, "batch_list/" + std::string(scene) + "/im1.ppm", scene[0] + 2);
  }
  writeText(root / "pairs.txt",
            "# left right\n\nAdirondack/im0.ppm Adirondack/im1.ppm\n  Motorcycle/im0.ppm\tMotorcycle/im1.ppm\n");
  const fs::path out = root / "out";
  const Run r = cli("stereo --list '" + (root / "pairs.txt").string() + "' --weights '" + weights +
                    "' --iters 1 --uncertainty '" + out.string() + "' --out '" + out.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(contains(r.err, "2 pairs of 1 image size(s)"));
  for (const char* name : {"Adirondack_im0", "Motorcycle_im0"}) {
    CHECK(readPfm((out / (std::string(name) + ".pfm")).string()).shape == Shape{1, 1, 48, 70});
    CHECK(readPfm((out / (std::string(name) + "_uncertainty.pfm")).string()).shape == Shape{1, 1, 48, 70});
  }
  fs::remove_all(root);
  fs::remove(weights);
}

TEST_CASE("cogstereo stereo's batch errors name the file, line or option") {
  const fs::path root = tmp("batch_errors");
  fs::remove_all(root);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  writePpm(70, 48, "batch_errors/L/a.ppm");
  writePpm(70, 48, "batch_errors/L/b.ppm");
  writePpm(70, 48, "batch_errors/R/a.ppm");
  const std::string L = (root / "L").string(), R = (root / "R").string(), out = (root / "out").string();
  auto stereo = [&](const std::string& extra) { return cli("stereo --weights '" + weights + "' " + extra); };

  Run r = stereo("--left-dir '" + L + "' --right-dir '" + R + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "'" + L + "/b.ppm' has no right image: no '" + R + "/b.ppm'"));
  r = stereo("--left-dir '" + L + "' --out '" + out + "'");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "missing --right-dir"));
  r = stereo("--left-dir '" + L + "' --right-dir '" + R + "' --left '" + L + "/a.ppm' --out '" + out + "'");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "give one of: --left L --right R, --list FILE, or --left-dir L --right-dir R"));
  r = stereo("--left-dir '" + L + "' --right-dir '" + R + "' --out '" + out + "' --json t.json");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--json writes one pair's timings; batch mode takes none"));
  r = stereo("--left-dir '" + (root / "none").string() + "' --right-dir '" + R + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "no folder '" + (root / "none").string() + "'"));

  const fs::path list = root / "pairs.txt";
  writeText(list, "L/a.ppm R/a.ppm\nL/b.ppm\n");
  r = stereo("--list '" + list.string() + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "pair list '" + list.string() + "' line 2: expected 'LEFT RIGHT', got 'L/b.ppm'"));
  writeText(list, "L/a.ppm R/a.ppm\nL/./a.ppm R/a.ppm\n");
  r = stereo("--list '" + list.string() + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "would both write outputs named 'a'"));
  writeText(list, "# nothing\n");
  r = stereo("--list '" + list.string() + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "pair list '" + list.string() + "' holds no pairs"));
  writeText(list, "L/a.ppm R/missing.ppm\n");
  r = stereo("--list '" + list.string() + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "cannot read image '" + (root / "R" / "missing.ppm").string() + "'"));
  r = stereo("--list '" + (root / "no-list.txt").string() + "' --out '" + out + "'");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "cannot read the pair list '" + (root / "no-list.txt").string() + "'"));
  fs::remove_all(root);
  fs::remove(weights);
}
