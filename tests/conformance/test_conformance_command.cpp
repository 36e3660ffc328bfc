// cogstereo conformance as a driver developer runs it, and its self-tests: faults injected
// inside chosen cases (--inject-fault) must each be reported as what they are — a flipped bit
// as Fail, an abort as Crash, a hang as Timeout — for that case alone while the rest of the run
// completes; a baseline, a flakes list, reruns and hash files must turn them into the statuses
// deqp-runner would give.
#include <doctest/doctest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "cli_util.hpp"

using namespace clitest;

namespace {

// Four exact binary-op cases, a few milliseconds each.
const std::string kFlip = "binary.add_2x6x5x7_and_2x6x5x7.exact.default.auto.none";
const std::string kCrash = "binary.add_2x6x5x7_and_1x6x1x1.exact.default.auto.none";
const std::string kHang = "binary.add_2x6x5x7_and_1x1x1x1.exact.default.auto.none";
const std::string kPass = "binary.add_2x6x5x7_and_2x1x5x7.exact.default.auto.none";
const std::string kFour = kFlip + "," + kCrash + "," + kHang + "," + kPass;

struct Row {
  std::string status, line;
};

// results.csv by case: its status and the whole line (the detail is the last field).
std::map<std::string, Row> results(const fs::path& dir) {
  std::map<std::string, Row> rows;
  std::istringstream in(slurp(dir / "results.csv"));
  std::string line;
  std::getline(in, line);
  CHECK(line == "case,status,seconds,check,max_abs,max_rel,max_ulp,hash,detail");
  while (std::getline(in, line)) {
    const size_t a = line.find(','), b = line.find(',', a + 1);
    rows[line.substr(0, a)] = {line.substr(a + 1, b - a - 1), line};
  }
  return rows;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a flipped bit, a crash and a hang are Fail, Crash and Timeout for their cases, and the run completes") {
  const fs::path out = tmp("conformance_faults");
  const Run r =
      cli("conformance --filter " + kFour + " --inject-fault flip:" + kFlip + ",crash:" + kCrash + ",hang:" + kHang +
          " --timeout 6 --jobs 2 --out '" + out.string() + "' --junit '" + (out / "junit.xml").string() + "'");
  CHECK_MESSAGE(r.code == 1, r.out << r.err);
  auto rows = results(out);
  REQUIRE(rows.size() == 4);
  CHECK(rows[kFlip].status == "Fail");
  CHECK_MESSAGE(has(rows[kFlip].line, "y: 1 elements differ from the reference"), rows[kFlip].line);
  CHECK(rows[kCrash].status == "Crash");
  CHECK_MESSAGE(has(rows[kCrash].line, "the worker was killed by signal 6"), rows[kCrash].line);
  CHECK(rows[kHang].status == "Timeout");
  CHECK_MESSAGE(has(rows[kHang].line, "no result after 6 s; the worker was killed"), rows[kHang].line);
  CHECK(rows[kPass].status == "Pass");
  // The summary names each, and failures.csv lists the three with what they gave.
  CHECK(has(r.out, "Fail: " + kFlip));
  CHECK(has(r.out, "Crash: " + kCrash));
  CHECK(has(r.out, "Timeout: " + kHang));
  CHECK(has(r.out, "4 cases on "));
  CHECK(has(r.out, "profile     cases   Pass   Skip  other  exact ulp"));
  CHECK(has(r.out, "\nnone            4      1      0      3"));
  CHECK(slurp(out / "failures.csv") == kFlip + ",Fail\n" + kCrash + ",Crash\n" + kHang + ",Timeout\n");
  const std::string junit = slurp(out / "junit.xml");
  CHECK(has(junit, "tests=\"4\" failures=\"1\" errors=\"2\" skipped=\"0\""));
  CHECK(has(junit, "name=\"" + kPass + "\""));
  const std::string json = slurp(out / "results.json");
  CHECK(has(json, "\"counts\": {\"Pass\": 1, \"Fail\": 1, \"Crash\": 1, \"Timeout\": 1"));

  // The failures.csv as --baseline: the same faults are ExpectedFail and the run exits 0.
  const fs::path again = tmp("conformance_baseline");
  const std::string baseline = " --baseline '" + (out / "failures.csv").string() + "'";
  Run b = cli("conformance --filter " + kFour + " --inject-fault flip:" + kFlip + ",crash:" + kCrash +
              ",hang:" + kHang + " --timeout 6 --jobs 2" + baseline + " --out '" + again.string() + "'");
  CHECK_MESSAGE(b.code == 0, b.out << b.err);
  rows = results(again);
  CHECK(rows[kFlip].status == "ExpectedFail");
  CHECK(rows[kCrash].status == "ExpectedFail");
  CHECK(rows[kHang].status == "ExpectedFail");
  CHECK(rows[kPass].status == "Pass");
  // The next baseline still holds them, with what they gave.
  CHECK(slurp(again / "failures.csv") == slurp(out / "failures.csv"));
  fs::remove_all(again);

  // Without the crash and the hang, the baseline's Crash and Timeout pass: UnexpectedPass, exit 1.
  b = cli("conformance --filter " + kFour + " --inject-fault flip:" + kFlip + baseline);
  CHECK(b.code == 1);
  CHECK_MESSAGE(has(b.out, "UnexpectedPass: " + kCrash + ": the baseline expects Crash"), b.out);
  CHECK(has(b.out, "UnexpectedPass: " + kHang + ": the baseline expects Timeout"));
  CHECK(!has(b.out, "UnexpectedPass: " + kFlip));
  fs::remove_all(out);
}

TEST_CASE("a failure that passes on its rerun is a Flake, as is one on the flakes list, and neither fails the run") {
  Run r = cli("conformance --filter " + kFlip + "," + kPass + " --inject-fault flip-once:" + kFlip);
  CHECK_MESSAGE(r.code == 0, r.out << r.err);
  CHECK(has(r.out, "Flake: " + kFlip + ": Fail on the first run ("));
  CHECK(has(r.out, "), Pass on the rerun"));
  const fs::path flakes = tmp("flakes.txt");
  std::ofstream(flakes) << "# known flaky\nbinary.add_2x6x5x7_and_2x6x5x7.*\n";
  r = cli("conformance --filter " + kFlip + " --inject-fault flip:" + kFlip + " --flakes '" + flakes.string() + "'");
  CHECK_MESSAGE(r.code == 0, r.out << r.err);
  CHECK(has(r.out, "Flake: " + kFlip + ": on the flakes list: "));
  fs::remove(flakes);
}

TEST_CASE("--hashes --record writes each case's output hash, and a later run whose bits differ fails that case") {
  const fs::path hashes = tmp("hashes.csv");
  fs::remove(hashes);
  Run r = cli("conformance --filter " + kFlip + "," + kPass + " --hashes '" + hashes.string() + "' --record");
  REQUIRE_MESSAGE(r.code == 0, r.out << r.err);
  const std::string recorded = slurp(hashes);
  CHECK(has(recorded, "# cogstereo conformance output hashes"));
  CHECK(has(recorded, "\n" + kFlip + ","));
  CHECK(has(recorded, "\n" + kPass + ","));
  r = cli("conformance --filter " + kFlip + "," + kPass + "," + kCrash + " --hashes '" + hashes.string() + "'");
  CHECK_MESSAGE(r.code == 0, r.out << r.err);
  CHECK(has(r.out, "1 cases have no hash in " + hashes.string() + " (--record adds them)"));
  CHECK(!has(r.out, "was not recorded on this device"));
  // A driver whose bits changed: here the recorded hash of one case is not its own.
  std::string edited = recorded;
  const size_t at = edited.find(kPass + ",") + kPass.size() + 1;
  edited.replace(at, 16, "0000000000000001");
  std::ofstream(hashes) << edited;
  r = cli("conformance --filter " + kFlip + "," + kPass + " --hashes '" + hashes.string() + "'");
  CHECK(r.code == 1);
  CHECK_MESSAGE(has(r.out, "Fail: " + kPass + ": the output bits changed: hash "), r.out);
  CHECK(has(r.out, " records 0000000000000001"));
  fs::remove(hashes);
}

TEST_CASE(
    "a reproducible model case runs twice (and on lavapipe under a second thread count), and a changed bit fails it") {
  const std::string c = "models.igev_tiny_64x96.reproducible.none";
  const fs::path out = tmp("conformance_reproducible");
  Run r = cli("conformance --filter " + c + " --out '" + out.string() + "'");
  CHECK_MESSAGE(r.code == 0, r.out << r.err);
  if (has(r.err, "llvmpipe")) CHECK(has(slurp(out / "results.csv"), ",the same bits under LP_NUM_THREADS="));
  fs::remove_all(out);
  r = cli("conformance --filter " + c + " --inject-fault flip:" + c);
  CHECK(r.code == 1);
  // The flip reaches every output of the first run (the stages included), so all of them differ.
  CHECK_MESSAGE(has(r.out, "Fail: " + c + ": the second run's bits differ in "), r.out);
  CHECK(has(r.out, " outputs: all_pairs_corr (1 elements), context.0 (1 elements), context.1 (1 elements), ..."));
}

TEST_CASE("--fraction shards the selection, and bad options are usage errors naming the value") {
  const Run all = cli("conformance --list --filter 'binary.*.none'");
  const Run one = cli("conformance --list --filter 'binary.*.none' --fraction 1/2");
  const Run two = cli("conformance --list --filter 'binary.*.none' --fraction 2/2");
  REQUIRE(all.code == 0);
  std::istringstream a(all.out), x(one.out), y(two.out);
  std::string line, merged;
  for (int i = 0; std::getline(a, line); ++i) {
    std::string from;
    std::getline(i % 2 ? y : x, from);
    CHECK(from == line);
  }
  CHECK(cli("conformance --fraction 3/2").err.find("--fraction must be N/M with 1 <= N <= M, got '3/2'") !=
        std::string::npos);
  CHECK(cli("conformance --record").err.find("--record needs --hashes FILE") != std::string::npos);
  const Run none = cli("conformance --filter 'no.such.*'");
  CHECK(none.code == 2);
  CHECK(none.err.find("no case matches the selection (of ") != std::string::npos);
  const Run fault = cli("conformance --inject-fault melt:x");
  CHECK(fault.code == 1);
  CHECK(fault.err.find("fault 'melt:x' is not <kind>:<glob>") != std::string::npos);
  const Run device = cli("conformance --filter " + kPass + " --device no-such-gpu");
  CHECK(device.code == 1);
  CHECK(device.err.find("no device matches 'no-such-gpu'") != std::string::npos);
}
