// cogstereo conformance: the runtime's kernels and models as a test suite for a Vulkan driver.
// The cases (conformance/cases.hpp) run in worker processes of this same binary
// (--worker), so that a crash or a hang is one case's result; see docs/conformance.md.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/progress_bar.hpp"
#include "cogstereo/error.hpp"
#include "conformance/session.hpp"
#include "conformance/worker.hpp"
#include "vk/device_info.hpp"

namespace cogstereo::cli {

namespace conf = cogstereo::conformance;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// --fraction N/M: shard N (1-based) of M, every M-th case from the N-th.
std::pair<long long, long long> parseFraction(const std::string& s) {
  const size_t slash = s.find('/');
  long long n = 0, m = 0;
  size_t usedN = 0, usedM = 0;
  try {
    n = std::stoll(s.substr(0, slash), &usedN);
    m = std::stoll(s.substr(slash + 1), &usedM);
  } catch (const std::exception&) {
    usedN = 0;
  }
  if (slash == std::string::npos || usedN != slash || usedM != s.size() - slash - 1 || m < 1 || n < 1 || n > m)
    throw UsageError{"--fraction must be N/M with 1 <= N <= M, got '" + s + "'"};
  return {n, m};
}

std::string selfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error(ErrorKind::Io, "cannot find this executable (/proc/self/exe) to start conformance workers");
  return p.string();
}

conf::CaseSource caseSource(const Args& args) {
  return {args.get("data").value_or(COGSTEREO_GOLDEN_DIR),
          args.get("bundled-weights").value_or(COGSTEREO_BUNDLED_WEIGHTS)};
}

}  // namespace

int conformanceCommand(int argc, char** argv) {
  Args args("conformance",
            "Runs the runtime's kernel cases (every op and kernel variant over a shape sweep, each read path and "
            "device profile) and its model goldens on a Vulkan driver, each case in a worker process with a "
            "timeout, and reports Pass, Fail, Crash, Timeout, Skip, Flake, ExpectedFail and UnexpectedPass per "
            "case (docs/conformance.md). Exits 0 only when nothing unexpected happened.");
  args.option("filter", "GLOB[,GLOB]", "only the cases whose names match one of the globs")
      .flag("quick", "a selection covering every op family and model (under 2 minutes on lavapipe)")
      .option("fraction", "N/M", "shard N of M: every M-th selected case, from the N-th")
      .option("baseline", "FAILS.csv", "known failures (a previous failures.csv): they become ExpectedFail")
      .option("flakes", "FILE", "globs of known flaky cases, one per line: their failures become Flake")
      .option("out", "DIR", "write results.csv, failures.csv and results.json there")
      .option("junit", "FILE", "write a JUnit XML report")
      .option("hashes", "FILE", "compare every output's bits with the hashes recorded in FILE")
      .flag("record", "with --hashes: record this run's hashes into FILE instead")
      .option("jobs", "N", "worker processes at once (default: the number of CPUs)")
      .option("timeout", "S", "seconds a case may take before it is a Timeout, models 10 times as long (default 60)")
      .option("data", "DIR", "the model goldens (default: the source tree's tests/data)")
      .option("bundled-weights", "FILE", "the demo weights its golden runs (default: weights/bundled/)")
      .flag("list", "print the selected cases and their checks, run nothing")
      .option("inject-fault", "KIND:GLOB[,...]",
              "self-test: flip, flip-once, crash or hang inside the matching cases (docs/conformance.md)")
      .flag("worker", "internal: run the cases named on standard input (what each worker process is)")
      .option("result-fd", "FD", "internal: the worker's result pipe");
  addDeviceOptions(args);
  if (!args.parse(argc, argv, 2)) return 0;
  if (args.has("record") && !args.has("hashes")) throw UsageError{"--record needs --hashes FILE"};

  const std::vector<conf::Fault> faults = conf::parseFaults(args.get("inject-fault").value_or(""));
  const conf::CaseSource source = caseSource(args);
  const std::vector<conf::ConformanceCase> all = conf::conformanceCases(source);
  if (args.has("worker"))
    return conf::runWorker(all, contextOptions(args), faults, static_cast<int>(args.integer("result-fd", 3, 0, 1023)));

  std::vector<const conf::ConformanceCase*> selected;
  const std::vector<std::string> globs = splitCommas(args.get("filter").value_or(""));
  for (const conf::ConformanceCase& c : all)
    if ((!args.has("quick") || c.quick) && (globs.empty() || conf::matchesAny(globs, c.name))) selected.push_back(&c);
  if (auto f = args.get("fraction")) {
    const auto [n, m] = parseFraction(*f);
    std::vector<const conf::ConformanceCase*> shard;
    for (size_t i = static_cast<size_t>(n - 1); i < selected.size(); i += static_cast<size_t>(m))
      shard.push_back(selected[i]);
    selected = std::move(shard);
  }
  if (selected.empty()) throw UsageError{"no case matches the selection (of " + std::to_string(all.size()) + ")"};
  if (args.has("list")) {
    for (const auto* c : selected) std::printf("%s %s\n", c->name.c_str(), conf::checkKindName(c->kind));
    return 0;
  }

  // The device, opened once here so that a bad --device fails before any worker starts, and
  // named to the workers by index so that they all open this one.
  DeviceInfo device;
  {
    Context context(contextOptions(args));
    device = context.device();
  }
  conf::SessionOptions o;
  const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
  o.workers.executable = selfExecutable();
  o.workers.args = {"conformance", "--worker",       "--device",          std::to_string(device.index),
                    "--data",      source.goldenDir, "--bundled-weights", source.bundledWeights};
  if (args.has("validation")) o.workers.args.push_back("--validation");
  if (auto f = args.get("inject-fault")) o.workers.args.insert(o.workers.args.end(), {"--inject-fault", *f});
  o.workers.jobs = static_cast<int>(args.integer("jobs", cpus, 1, 256));
  o.workers.timeoutSeconds = args.number("timeout").value_or(60.0);
  if (o.workers.timeoutSeconds <= 0) throw UsageError{"--timeout must be positive"};
  if (auto b = args.get("baseline")) o.baseline = conf::readBaseline(*b);
  if (auto f = args.get("flakes")) o.flakes = conf::readFlakes(*f);
  o.hashFile = args.get("hashes");
  o.record = args.has("record");
  // lavapipe's default is one rasterizer thread per CPU: the other count is 1 (2 on one CPU).
  if (vk::isLavapipe(device)) o.otherThreadCount = cpus > 1 ? 1 : 2;
  const std::string driver = vk::driverDescription(device);
  o.driverLine = "# " + device.name + ", " + driver;

  std::fprintf(stderr, "conformance: %zu of %zu cases on %s (%s), %d workers\n", selected.size(), all.size(),
               device.name.c_str(), driver.c_str(), o.workers.jobs);
  const auto t0 = std::chrono::steady_clock::now();
  conf::SessionResult session;
  {
    // A bar on a terminal; in a log (CI), a line a minute, so a long run shows it is alive.
    std::unique_ptr<ProgressBar> bar;
    std::string shown;
    const bool terminal = ::isatty(STDERR_FILENO);
    auto lastLine = std::chrono::steady_clock::now();
    session = conf::runSession(selected, o, [&](const std::string& phase, int done, int total) {
      if (phase != shown) {
        bar = std::make_unique<ProgressBar>("conformance " + phase);
        shown = phase;
      }
      bar->update(done, total);
      const auto now = std::chrono::steady_clock::now();
      if (!terminal && now - lastLine > std::chrono::minutes(1)) {
        std::fprintf(stderr, "conformance %s: %d of %d done\n", phase.c_str(), done, total);
        lastLine = now;
      }
    });
  }
  const std::vector<conf::CaseReport>& reports = session.reports;
  const conf::RunInfo info{device.name, driver,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  conf::printSummary(stdout, reports, info);
  if (session.unrecordedHashes > 0)
    std::printf("%d cases have no hash in %s (--record adds them)\n", session.unrecordedHashes, o.hashFile->c_str());
  if (session.hashesFromOtherDriver)
    std::printf("%s was not recorded on this device and driver (%s)\n", o.hashFile->c_str(), o.driverLine.c_str() + 2);
  if (auto dir = args.get("out")) {
    fs::create_directories(*dir);
    conf::writeResultsCsv((fs::path(*dir) / "results.csv").string(), reports);
    conf::writeFailuresCsv((fs::path(*dir) / "failures.csv").string(), reports);
    conf::writeJson((fs::path(*dir) / "results.json").string(), reports, info);
  }
  if (auto j = args.get("junit")) conf::writeJunit(*j, reports, info);
  return conf::unexpectedCount(reports) == 0 ? 0 : 1;
}

}  // namespace cogstereo::cli
