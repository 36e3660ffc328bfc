// The conformance suite's pieces in-process: the case list (every op, unique names, the quick
// selection), a case run against the same kernel-case tables ctest runs, a skip for a variant
// the planned device cannot take, the comparison's ulp measure, the worker's result lines and
// the files a run is held against.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "conformance/cases.hpp"
#include "conformance/expectations.hpp"
#include "conformance/worker.hpp"
#include "test_util.hpp"

using namespace testutil;
namespace conf = cogstereo::conformance;
namespace fs = std::filesystem;

namespace {

const std::vector<conf::ConformanceCase>& allCases() {
  static const auto cases = conf::conformanceCases({COGSTEREO_TEST_DATA, COGSTEREO_TEST_BUNDLED_WEIGHTS});
  return cases;
}

const conf::ConformanceCase& byName(const std::string& name) {
  for (const auto& c : allCases())
    if (c.name == name) return c;
  FAIL("no case " << name);
  throw;
}

fs::path tmpFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("cogstereo_conf_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST_CASE(
    "the suite has every op's kernel cases under each read path and profile, the models, and --quick covers all") {
  std::set<std::string> families, quickFamilies, names;
  int models = 0;
  for (const auto& c : allCases()) {
    families.insert(c.family);
    if (c.quick) quickFamilies.insert(c.family);
    names.insert(c.name);
    models += c.family == "models";
  }
  CHECK(names.size() == allCases().size());
  for (size_t op = 0; op < kOpCount; ++op) {
    const std::string family = opKindName(static_cast<OpKind>(op));
    CHECK_MESSAGE(quickFamilies.count(family), family);
  }
  CHECK(quickFamilies.count("models"));
  CHECK(families.count("dispatch_folding"));
  CHECK(!quickFamilies.count("dispatch_folding"));
  // The 16 goldens in tests/data, each checked under three profiles and for reproducibility.
  CHECK(models == 16 * 4);
  // One kernel-case run, six ways: two read paths by three profiles.
  for (const char* reads : {"auto", "storage"})
    for (const char* profile : {"none", "desktop", "mobile"})
      CHECK(names.count(std::string("conv2d.1x1.exact.shared.") + reads + "." + profile));
}

TEST_CASE("a case name is one shell word") {
  CHECK(conf::slug("Winograd 16->16 @8x8, whole tiles") == "winograd_16_16_8x8_whole_tiles");
  CHECK(conf::slug("  GELU (erf)  ") == "gelu_erf");
  for (const auto& c : allCases()) CHECK_MESSAGE(c.name.find_first_of(" ,\t\"'") == std::string::npos, c.name);
}

TEST_CASE("a conformance case runs the kernel case ctest runs, and a flipped bit in its output fails it") {
  const conf::ConformanceCase& c = byName("conv2d.1x1.exact.direct.auto.none");
  CHECK(c.kind == conf::CheckKind::Exact);
  const conf::CaseOutcome pass = c.run(context(), {});
  CHECK_MESSAGE(pass.status == conf::Status::Pass, pass.detail);
  CHECK(pass.hash != 0);
  CHECK(pass.errors.maxUlp == 0);
  const conf::CaseOutcome again = c.run(context(), {});
  CHECK(again.hash == pass.hash);
  const conf::CaseOutcome flipped = c.run(context(), [](std::map<std::string, HostTensor>& out) {
    out.at("y").data[3] = std::nextafter(out.at("y").data[3], 100.0f);
  });
  CHECK(flipped.status == conf::Status::Fail);
  CHECK(flipped.detail.find("y: 1 elements differ from the reference") != std::string::npos);
  CHECK(flipped.errors.maxUlp == 1);
  CHECK(flipped.hash != pass.hash);
}

TEST_CASE("a variant the planned device cannot take is a Skip naming what it lacks") {
  // gemm_subgroup runs on CPU drivers only: under a GPU profile its variant cannot run.
  const conf::ConformanceCase& c = byName("conv2d.winograd_128_128_12x10.random.direct_subgroup_gemm.auto.mobile");
  const conf::CaseOutcome o = c.run(context(), {});
  CHECK(o.status == conf::Status::Skip);
  CHECK(o.detail == "gemm_subgroup runs on CPU drivers only; the planned device is a GPU");
  if (isLavapipe()) {
    const conf::CaseOutcome none =
        byName("conv2d.winograd_128_128_12x10.random.direct_subgroup_gemm.auto.none").run(context(), {});
    CHECK_MESSAGE(none.status == conf::Status::Pass, none.detail);
  }
}

TEST_CASE("the ulp distance counts the floats between two values") {
  CHECK(check::ulpDistance(1.0f, 1.0f) == 0);
  CHECK(check::ulpDistance(1.0f, std::nextafter(1.0f, 2.0f)) == 1);
  CHECK(check::ulpDistance(-0.0f, 0.0f) == 0);
  const float tiny = std::nextafter(0.0f, 1.0f);
  CHECK(check::ulpDistance(-tiny, tiny) == 2);
  CHECK(check::ulpDistance(2.0f, 1.0f) == (1 << 23));
}

TEST_CASE("a worker's result line carries the outcome through the pipe, whatever the detail holds") {
  conf::WireResult r;
  r.name = "conv2d.1x1.exact.direct.auto.none";
  r.outcome.status = conf::Status::Fail;
  r.outcome.detail = "y: 2 elements differ\tsee\nbelow, \"quoted\"";
  r.outcome.errors.maxAbs = 0.125;
  r.outcome.errors.maxRel = 3.5e-7;
  r.outcome.errors.maxUlp = 17;
  r.outcome.hash = 0x0123456789abcdefull;
  r.seconds = 1.5;
  std::string line = conf::encodeResult(r);
  REQUIRE(line.back() == '\n');
  line.pop_back();
  CHECK(line.find('\n') == std::string::npos);
  const auto back = conf::decodeResult(line);
  REQUIRE(back);
  CHECK(back->name == r.name);
  CHECK(back->outcome.status == conf::Status::Fail);
  CHECK(back->outcome.detail == "y: 2 elements differ see below, \"quoted\"");
  CHECK(back->outcome.errors.maxAbs == 0.125);
  CHECK(back->outcome.errors.maxUlp == 17);
  CHECK(back->outcome.hash == r.outcome.hash);
  CHECK(!conf::decodeResult("garbage"));
}

TEST_CASE("faults, baselines, flakes lists and hash files are read strictly, errors naming the line") {
  CHECK(conf::parseFaults("flip:a.*,hang:b").size() == 2);
  CHECK(errorOf([] { conf::parseFaults("melt:a"); }).find("fault 'melt:a' is not <kind>:<glob>") == 0);
  CHECK(errorOf([] { conf::parseFaults("crash"); }) == "fault 'crash' names no cases: expected crash:<glob>");

  const fs::path baseline = tmpFile("baseline.csv", "# known\nconv2d.a,Fail\n\nmodels.b,Timeout\n");
  const auto b = conf::readBaseline(baseline.string());
  CHECK(b.size() == 2);
  CHECK(b.at("models.b") == conf::Status::Timeout);
  const fs::path bad = tmpFile("bad.csv", "conv2d.a,Fail\nconv2d.b,Pass\n");
  CHECK(errorOf([&] { conf::readBaseline(bad.string()); }) ==
        "'" + bad.string() +
            "' line 2 is 'conv2d.b,Pass', expected <case>,<status> with status Fail, Crash or Timeout (the "
            "failures.csv of a run)");
  CHECK(errorOf([] { conf::readBaseline("/no/such/baseline.csv"); }) ==
        "cannot read the baseline '/no/such/baseline.csv'");

  const fs::path flakes = tmpFile("flakes.txt", "# flaky on this driver\nattention.*.mobile\n");
  CHECK(conf::matchesAny(conf::readFlakes(flakes.string()), "attention.x.exact.default.auto.mobile"));
  CHECK(!conf::matchesAny(conf::readFlakes(flakes.string()), "attention.x.exact.default.auto.none"));

  const fs::path hashes = fs::temp_directory_path() / ("cogstereo_conf_" + std::to_string(::getpid()) + "_h.csv");
  conf::writeHashes(hashes.string(), {{"# driver"}, {{"a.b", 0xfedcba9876543210ull}, {"c.d", 1}}});
  const conf::HashFile h = conf::readHashes(hashes.string());
  CHECK(h.comments == std::vector<std::string>{"# driver"});
  CHECK(h.hashes.at("a.b") == 0xfedcba9876543210ull);
  CHECK(h.hashes.at("c.d") == 1);
  const fs::path badHash = tmpFile("badhash.csv", "a.b,12345\n");
  CHECK(errorOf([&] { conf::readHashes(badHash.string()); }).find("line 1 is 'a.b,12345', expected <case>,<16 hex") !=
        std::string::npos);
  for (const fs::path& p : {baseline, bad, flakes, hashes, badHash}) fs::remove(p);
}
