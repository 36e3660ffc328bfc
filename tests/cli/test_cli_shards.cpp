// Datasets split over processes (docs/cluster.md): cogstereo eval --shard I/N --results DIR and
// --merge DIR give a single run's table, CSV and JSON; a killed shard reruns alone over what it
// finished; cogstereo stereo --shard writes each pair once and skips pairs already written.
#include <doctest/doctest.h>

#include <regex>

#include "cli_util.hpp"
#include "middlebury_tree.hpp"

using namespace clitest;

namespace {

constexpr int kW = 96, kH = 64;  // the tiny IGEV's golden size

// The JSON without its timings, which no two runs share.
std::string withoutTimings(const std::string& json) {
  return std::regex_replace(json, std::regex("\"inference_ms\": [0-9.]+"), "\"inference_ms\": T");
}

}  // namespace

TEST_CASE("cogstereo eval shards merge into one run's table, CSV and JSON, and a killed shard reruns alone") {
  const fs::path root = tmp("shard_tree"), results = tmp("shard_results");
  fs::remove_all(root);
  fs::remove_all(results);
  const char* scenes[] = {"Adirondack", "Bicycle", "Jadeplant", "Motorcycle", "Piano"};
  for (int i = 0; i < 5; ++i) writeMiddleburyScene(root / "trainingQ" / scenes[i], kW, kH, 2 * i);
  const std::string weights = tinyWeights("igev-tiny_64x96", "igev");
  const std::string common =
      "eval --dataset middlebury --root '" + root.string() + "' --weights '" + weights + "' --iters 2";
  const fs::path oneCsv = tmp("one.csv"), oneJson = tmp("one.json"), csv = tmp("merged.csv"), json = tmp("merged.json");
  const Run one = cli(common + " --csv '" + oneCsv.string() + "' --json '" + oneJson.string() + "'");
  REQUIRE_MESSAGE(one.code == 0, one.err);

  auto shard = [&](int i, const std::string& extra = "") {
    return cli(common + " --shard " + std::to_string(i) + "/2 --results '" + results.string() + "'" + extra);
  };
  auto merge = [&] {
    return cli("eval --merge '" + results.string() + "' --csv '" + csv.string() + "' --json '" + json.string() + "'");
  };
  Run r = shard(0);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err.find("3 scene(s), shard 0/2 (0 from ") != std::string::npos);  // scenes 0, 2, 4
  // Merging before every shard has finished names the missing one.
  r = merge();
  CHECK(r.code == 1);
  CHECK(r.err.find("shard(s) 1 of 2 have not finished (no summary): rerun them, then merge") != std::string::npos);
  r = shard(1);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  r = merge();
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out == one.out);
  CHECK(slurp(csv) == slurp(oneCsv));
  CHECK(withoutTimings(slurp(json)) == withoutTimings(slurp(oneJson)));
  CHECK(r.err.find("5 scene(s) merged from ") != std::string::npos);

  // Shard 1 killed after its first scene: its summary and its second scene's record are gone.
  fs::remove(results / "shard-1-of-2.json");
  fs::remove(results / "scenes" / "000003.json");
  r = shard(1);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err.find("2 scene(s), shard 1/2 (1 from ") != std::string::npos);
  r = merge();
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out == one.out);
  CHECK(slurp(csv) == slurp(oneCsv));

  // Another run's results are never mixed in.
  r = shard(0, " --max-scenes 4");
  CHECK(r.code == 1);
  CHECK(r.err.find("holds another run's results") != std::string::npos);
  CHECK(r.err.find("give another results directory") != std::string::npos);
  // Another weights file, even of the same model, is another run.
  const std::string retrained = tmp("retrained.safetensors").string();
  fs::copy_file(weights, retrained, fs::copy_options::overwrite_existing);
  r = cli("eval --dataset middlebury --root '" + root.string() + "' --weights '" + retrained +
          "' --iters 2 --shard 0/2 --results '" + results.string() + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("igev-tiny_64x96.safetensors (") != std::string::npos);  // the records' file
  CHECK(r.err.find("retrained.safetensors (") != std::string::npos);        // this run's
  fs::remove(retrained);
  r = cli(common + " --shard 0/2");
  CHECK(r.code == 2);
  CHECK(r.err.find("--shard needs --results DIR, which --merge reads") != std::string::npos);
  r = cli("eval --merge '" + results.string() + "' --iters 3");
  CHECK(r.code == 2);
  CHECK(r.err.find("--merge combines finished shards' results: --iters does not apply") != std::string::npos);
  r = cli("eval --merge '" + tmp("no_such_results").string() + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("does not exist") != std::string::npos);
  fs::remove_all(root);
  fs::remove_all(results);
  for (const fs::path& p : {oneCsv, oneJson, csv, json, fs::path(weights)}) fs::remove(p);
}

TEST_CASE("cogstereo stereo --shard writes each pair once across shards and skips pairs already written") {
  const fs::path left = tmp("shard_left"), right = tmp("shard_right"), out = tmp("shard_out"), one = tmp("one_out");
  for (const fs::path& d : {left, right, out, one}) {
    fs::remove_all(d);
    fs::create_directories(d);
  }
  for (int i = 0; i < 4; ++i) {
    const std::string name = "pair" + std::to_string(i) + ".ppm";
    fs::copy_file(writePpm(kW, kH, "l.ppm", 2 * i), left / name);
    fs::copy_file(writePpm(kW, kH, "r.ppm", 2 * i + 3), right / name);
  }
  const std::string common =
      "stereo --model sgbm --left-dir '" + left.string() + "' --right-dir '" + right.string() + "' --out ";
  Run r = cli(common + "'" + one.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const fs::path results = tmp("shard_results.json");
  for (int i = 0; i < 2; ++i) {
    r = cli(common + "'" + out.string() + "' --shard " + std::to_string(i) + "/2 --results '" + results.string() + "'");
    REQUIRE_MESSAGE(r.code == 0, r.err);
    CHECK(r.err.find("2 pairs, shard " + std::to_string(i) + "/2 of 1 image size(s)") != std::string::npos);
  }
  for (int i = 0; i < 4; ++i) {
    const std::string pfm = "pair" + std::to_string(i) + ".pfm";
    CHECK(slurp(out / pfm) == slurp(one / pfm));
  }
  // The four outputs, and no partial file beside them.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    CHECK(e.path().filename().string().rfind(".partial.", 0) != 0);
    ++files;
  }
  CHECK(files == 4);
  // A rerun of shard 1 (pairs 1 and 3) after pair 3's output was lost runs pair 3 alone.
  fs::remove(out / "pair3.pfm");
  r = cli(common + "'" + out.string() + "' --shard 1/2 --results '" + results.string() + "'");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err.find("2 pairs, shard 1/2 (1 already done)") != std::string::npos);
  CHECK(slurp(out / "pair3.pfm") == slurp(one / "pair3.pfm"));
  const std::string summary = slurp(results);
  CHECK(summary.find("\"shard\": 1, \"shards\": 2, \"pairs_total\": 4") != std::string::npos);
  CHECK(summary.find("{\"index\": 1, \"name\": \"pair1\", \"ran\": false, \"inference_ms\": null}") !=
        std::string::npos);
  CHECK(summary.find("{\"index\": 3, \"name\": \"pair3\", \"ran\": true, \"inference_ms\": ") != std::string::npos);
  // Without --results a shard leaves its record beside its outputs.
  r = cli(common + "'" + out.string() + "' --shard 0/2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err.find("2 pairs, shard 0/2 (2 already done)") != std::string::npos);
  CHECK(slurp(out / "shard-0-of-2.json").find("\"shard\": 0, \"shards\": 2, \"pairs_total\": 4") != std::string::npos);
  r = cli("stereo --model sgbm --left '" + (left / "pair0.ppm").string() + "' --right '" +
          (right / "pair0.ppm").string() + "' --out '" + (out / "x.pfm").string() + "' --shard 0/2");
  CHECK(r.code == 2);
  CHECK(r.err.find("--shard applies to batch mode (--list, --left-dir)") != std::string::npos);
  for (const fs::path& d : {left, right, out, one}) fs::remove_all(d);
  fs::remove(results);
}
