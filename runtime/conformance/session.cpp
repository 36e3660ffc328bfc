#include "conformance/session.hpp"

#include <algorithm>

namespace cogstereo::conformance {

namespace {

// Runs the reports' cases selected by `pick` again; returns the indices and their runs.
std::pair<std::vector<size_t>, std::vector<CaseRun>> rerun(
    const std::vector<CaseReport>& reports, const std::function<bool(const CaseReport&)>& pick, int attempt,
    const WorkerSetup& setup, const std::string& phase,
    const std::function<void(const std::string&, int, int)>& progress) {
  std::vector<size_t> which;
  std::vector<const ConformanceCase*> cases;
  for (size_t i = 0; i < reports.size(); ++i)
    if (pick(reports[i])) {
      which.push_back(i);
      cases.push_back(reports[i].testCase);
    }
  if (cases.empty()) return {};
  const int total = static_cast<int>(cases.size());
  auto runs = runInWorkers(cases, attempt, setup, [&](int done) {
    if (progress) progress(phase, done, total);
  });
  return {which, std::move(runs)};
}

void failWith(CaseReport& r, const std::string& why) {
  r.status = r.observed = Status::Fail;
  r.detail = r.detail.empty() ? why : r.detail + "; " + why;
}

}  // namespace

SessionResult runSession(const std::vector<const ConformanceCase*>& cases, const SessionOptions& o,
                         const std::function<void(const std::string&, int, int)>& progress) {
  SessionResult result;
  const int total = static_cast<int>(cases.size());
  const auto first = runInWorkers(cases, 1, o.workers, [&](int done) {
    if (progress) progress("cases", done, total);
  });
  std::vector<CaseReport>& reports = result.reports;
  reports.resize(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    CaseReport& r = reports[i];
    r.testCase = cases[i];
    r.status = r.observed = first[i].outcome.status;
    r.seconds = first[i].seconds;
    r.detail = first[i].outcome.detail;
    r.errors = first[i].outcome.errors;
    r.hash = first[i].outcome.hash;
  }

  // A failure that does not repeat is a flake.
  const auto [again, reruns] = rerun(
      reports, [](const CaseReport& r) { return isFailure(r.status); }, 2, o.workers, "reruns", progress);
  for (size_t k = 0; k < again.size(); ++k) {
    CaseReport& r = reports[again[k]];
    if (reruns[k].outcome.status == Status::Pass) {
      r.status = Status::Flake;
      r.detail = std::string(statusName(r.observed)) + " on the first run (" + r.detail + "), Pass on the rerun";
    }
  }

  // The reproducible cases' bits under another lavapipe thread count.
  if (o.otherThreadCount > 0) {
    WorkerSetup threads = o.workers;
    threads.env.emplace_back("LP_NUM_THREADS", std::to_string(o.otherThreadCount));
    const auto [which, runs] = rerun(
        reports,
        [](const CaseReport& r) { return r.testCase->kind == CheckKind::Reproducible && r.status == Status::Pass; }, 1,
        threads, "thread counts", progress);
    const std::string env = "LP_NUM_THREADS=" + std::to_string(o.otherThreadCount);
    for (size_t k = 0; k < which.size(); ++k) {
      CaseReport& r = reports[which[k]];
      const CaseOutcome& other = runs[k].outcome;
      if (other.status != Status::Pass)
        failWith(r, "under " + env + ": " + statusName(other.status) + " (" + other.detail + ")");
      else if (other.hash != r.hash)
        failWith(r, "under " + env + " the bits differ: hash " + hashHex(other.hash) + ", " + hashHex(r.hash) +
                        " with the default thread count");
      else
        r.detail = "the same bits under " + env;
    }
  }

  // The driver's recorded bits.
  if (o.hashFile) {
    HashFile file = readHashes(*o.hashFile);
    result.hashesFromOtherDriver =
        !o.record && std::find(file.comments.begin(), file.comments.end(), o.driverLine) == file.comments.end();
    for (CaseReport& r : reports) {
      if (r.hash == 0 || r.observed == Status::Crash || r.observed == Status::Timeout) continue;
      if (o.record) {
        file.hashes[r.testCase->name] = r.hash;
        continue;
      }
      const auto it = file.hashes.find(r.testCase->name);
      result.unrecordedHashes += it == file.hashes.end();
      if (it != file.hashes.end() && it->second != r.hash)
        failWith(r, "the output bits changed: hash " + hashHex(r.hash) + ", " + *o.hashFile + " records " +
                        hashHex(it->second));
    }
    if (o.record) {
      file.comments = {"# cogstereo conformance output hashes (check::outputHash): case,hash", o.driverLine};
      writeHashes(*o.hashFile, file);
    }
  }

  for (CaseReport& r : reports) {
    if (isFailure(r.status) && matchesAny(o.flakes, r.testCase->name)) {
      r.status = Status::Flake;
      r.detail = "on the flakes list: " + r.detail;
    }
    const auto expected = o.baseline.find(r.testCase->name);
    if (expected == o.baseline.end()) continue;
    if (isFailure(r.status)) {
      r.status = Status::ExpectedFail;
    } else if (r.status == Status::Pass) {
      r.status = Status::UnexpectedPass;
      r.detail = std::string("the baseline expects ") + statusName(expected->second);
    }
  }
  return result;
}

}  // namespace cogstereo::conformance
