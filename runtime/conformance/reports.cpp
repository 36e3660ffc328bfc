#include "conformance/reports.hpp"

#include <algorithm>
#include <fstream>
#include <map>

#include "cogstereo/error.hpp"
#include "conformance/expectations.hpp"
#include "weights/json.hpp"

namespace cogstereo::conformance {

namespace {

std::ofstream create(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  return f;
}

void closeOrThrow(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

// The cases of each device profile (the last part of a case name): their statuses, the largest
// ulp error of an exact case, the largest absolute error of a tolerance kernel case and of a
// model case, and the cases' seconds added up: the README's per-driver table.
void printProfileSummary(std::FILE* out, const std::vector<CaseReport>& reports) {
  struct Row {
    int cases = 0, pass = 0, skip = 0, other = 0;
    int64_t exactUlp = 0;
    double kernelAbs = 0, modelAbs = 0, seconds = 0;
  };
  std::map<std::string, Row> rows;
  for (const CaseReport& r : reports) {
    Row& row = rows[r.testCase->name.substr(r.testCase->name.rfind('.') + 1)];
    ++row.cases;
    row.pass += r.status == Status::Pass;
    row.skip += r.status == Status::Skip;
    row.other += r.status != Status::Pass && r.status != Status::Skip;
    row.seconds += r.seconds;
    if (r.testCase->kind == CheckKind::Exact) row.exactUlp = std::max(row.exactUlp, r.errors.maxUlp);
    if (r.testCase->kind != CheckKind::Tolerance) continue;
    double& worst = r.testCase->family == "models" ? row.modelAbs : row.kernelAbs;
    worst = std::max(worst, r.errors.maxAbs);
  }
  std::fprintf(out, "%-10s %6s %6s %6s %6s %10s %12s %12s %9s\n", "profile", "cases", "Pass", "Skip", "other",
               "exact ulp", "kernels abs", "models abs", "seconds");
  for (const auto& [profile, r] : rows)
    std::fprintf(out, "%-10s %6d %6d %6d %6d %10lld %12.2g %12.2g %9.0f\n", profile.c_str(), r.cases, r.pass, r.skip,
                 r.other, static_cast<long long>(r.exactUlp), r.kernelAbs, r.modelAbs, r.seconds);
}

}  // namespace

int unexpectedCount(const std::vector<CaseReport>& reports) {
  int n = 0;
  for (const CaseReport& r : reports) n += isUnexpected(r.status);
  return n;
}

void printSummary(std::FILE* out, const std::vector<CaseReport>& reports, const RunInfo& info) {
  std::map<std::string, std::map<Status, int>> byFamily;
  std::map<Status, int> total;
  for (const CaseReport& r : reports) {
    ++byFamily[r.testCase->family][r.status];
    ++total[r.status];
  }
  std::fprintf(out, "%-22s", "family");
  for (Status s : kAllStatuses)
    std::fprintf(out, " %*s", s == Status::ExpectedFail || s == Status::UnexpectedPass ? 14 : 7, statusName(s));
  std::fputc('\n', out);
  const auto row = [&](const std::string& name, std::map<Status, int>& counts) {
    std::fprintf(out, "%-22s", name.c_str());
    for (Status s : kAllStatuses)
      std::fprintf(out, " %*d", s == Status::ExpectedFail || s == Status::UnexpectedPass ? 14 : 7, counts[s]);
    std::fputc('\n', out);
  };
  for (auto& [family, counts] : byFamily) row(family, counts);
  row("total", total);
  printProfileSummary(out, reports);
  for (const CaseReport& r : reports)
    if (isUnexpected(r.status) || r.status == Status::Flake)
      std::fprintf(out, "%s: %s: %s\n", statusName(r.status), r.testCase->name.c_str(), r.detail.c_str());
  std::fprintf(out, "%zu cases on %s (%s) in %.1f s: %d unexpected\n", reports.size(), info.device.c_str(),
               info.driver.c_str(), info.seconds, unexpectedCount(reports));
}

void writeResultsCsv(const std::string& path, const std::vector<CaseReport>& reports) {
  std::ofstream f = create(path);
  f << "case,status,seconds,check,max_abs,max_rel,max_ulp,hash,detail\n";
  for (const CaseReport& r : reports)
    f << r.testCase->name << "," << statusName(r.status) << "," << number(r.seconds) << ","
      << checkKindName(r.testCase->kind) << "," << number(r.errors.maxAbs) << "," << number(r.errors.maxRel) << ","
      << r.errors.maxUlp << "," << (r.hash ? hashHex(r.hash) : "") << "," << csvField(r.detail) << "\n";
  closeOrThrow(f, path);
}

void writeFailuresCsv(const std::string& path, const std::vector<CaseReport>& reports) {
  std::ofstream f = create(path);
  // The observed status, so that cases the baseline already expected stay in the next one.
  for (const CaseReport& r : reports)
    if (isFailure(r.observed) && r.status != Status::Flake)
      f << r.testCase->name << "," << statusName(r.observed) << "\n";
  closeOrThrow(f, path);
}

void writeJson(const std::string& path, const std::vector<CaseReport>& reports, const RunInfo& info) {
  std::ofstream f = create(path);
  std::map<Status, int> counts;
  for (const CaseReport& r : reports) ++counts[r.status];
  f << "{\n  \"device\": " << json::quote(info.device) << ",\n  \"driver\": " << json::quote(info.driver)
    << ",\n  \"seconds\": " << number(info.seconds) << ",\n  \"counts\": {";
  bool first = true;
  for (Status s : kAllStatuses) {
    f << (first ? "" : ", ") << json::quote(statusName(s)) << ": " << counts[s];
    first = false;
  }
  f << "},\n  \"unexpected\": " << unexpectedCount(reports) << ",\n  \"cases\": [\n";
  for (size_t i = 0; i < reports.size(); ++i) {
    const CaseReport& r = reports[i];
    f << "    {\"case\": " << json::quote(r.testCase->name) << ", \"family\": " << json::quote(r.testCase->family)
      << ", \"check\": " << json::quote(checkKindName(r.testCase->kind))
      << ", \"status\": " << json::quote(statusName(r.status)) << ", \"seconds\": " << number(r.seconds)
      << ", \"max_abs\": " << number(r.errors.maxAbs) << ", \"max_rel\": " << number(r.errors.maxRel)
      << ", \"max_ulp\": " << r.errors.maxUlp << ", \"hash\": " << json::quote(r.hash ? hashHex(r.hash) : "")
      << ", \"detail\": " << json::quote(r.detail) << "}" << (i + 1 < reports.size() ? "," : "") << "\n";
  }
  f << "  ]\n}\n";
  closeOrThrow(f, path);
}

void writeJunit(const std::string& path, const std::vector<CaseReport>& reports, const RunInfo& info) {
  int failures = 0, errors = 0, skipped = 0;
  for (const CaseReport& r : reports) {
    failures += r.status == Status::Fail || r.status == Status::UnexpectedPass;
    errors += r.status == Status::Crash || r.status == Status::Timeout;
    skipped += r.status == Status::Skip;
  }
  std::ofstream f = create(path);
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\"cogstereo-conformance\" tests=\""
    << reports.size() << "\" failures=\"" << failures << "\" errors=\"" << errors << "\" skipped=\"" << skipped
    << "\" time=\"" << number(info.seconds) << "\" hostname=\"" << xmlEscape(info.device) << "\">\n";
  for (const CaseReport& r : reports) {
    f << "    <testcase classname=\"" << xmlEscape(r.testCase->family) << "\" name=\"" << xmlEscape(r.testCase->name)
      << "\" time=\"" << number(r.seconds) << "\"";
    const std::string message = xmlEscape(std::string(statusName(r.status)) + ": " + r.detail);
    if (r.status == Status::Fail || r.status == Status::UnexpectedPass)
      f << ">\n      <failure message=\"" << message << "\"/>\n    </testcase>\n";
    else if (r.status == Status::Crash || r.status == Status::Timeout)
      f << ">\n      <error message=\"" << message << "\"/>\n    </testcase>\n";
    else if (r.status == Status::Skip)
      f << ">\n      <skipped message=\"" << message << "\"/>\n    </testcase>\n";
    else if (r.status == Status::Flake || r.status == Status::ExpectedFail)
      f << ">\n      <system-out>" << message << "</system-out>\n    </testcase>\n";
    else
      f << "/>\n";
  }
  f << "  </testsuite>\n</testsuites>\n";
  closeOrThrow(f, path);
}

}  // namespace cogstereo::conformance
