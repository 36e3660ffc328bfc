#include "conformance/worker.hpp"

#include <fnmatch.h>
#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "cogstereo/error.hpp"

namespace cogstereo::conformance {

namespace {

// Tabs and line breaks would split a field or a line of the protocol (and of results.csv).
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

void flipLowestBits(std::map<std::string, HostTensor>& outputs) {
  for (auto& [name, t] : outputs) {
    if (t.data.empty()) continue;
    uint32_t bits;
    std::memcpy(&bits, &t.data[0], sizeof bits);
    bits ^= 1u;
    std::memcpy(&t.data[0], &bits, sizeof bits);
  }
}

check::Tamper tamperFor(const std::vector<Fault>& faults, const std::string& name, int attempt) {
  for (const Fault& f : faults) {
    if (fnmatch(f.glob.c_str(), name.c_str(), 0) != 0) continue;
    switch (f.kind) {
      case Fault::Kind::Flip:
        return flipLowestBits;
      case Fault::Kind::FlipOnce:
        if (attempt == 1) return flipLowestBits;
        break;
      case Fault::Kind::Crash:
        return [](std::map<std::string, HostTensor>&) { std::abort(); };
      case Fault::Kind::Hang:
        return [](std::map<std::string, HostTensor>&) {
          for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
        };
    }
  }
  return {};
}

void writeAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n <= 0) std::exit(4);  // the runner is gone
    done += static_cast<size_t>(n);
  }
}

}  // namespace

std::vector<Fault> parseFaults(const std::string& spec) {
  std::vector<Fault> faults;
  std::stringstream items(spec);
  std::string item;
  while (std::getline(items, item, ',')) {
    const size_t colon = item.find(':');
    const std::string kind = item.substr(0, colon);
    Fault f;
    if (kind == "flip")
      f.kind = Fault::Kind::Flip;
    else if (kind == "flip-once")
      f.kind = Fault::Kind::FlipOnce;
    else if (kind == "crash")
      f.kind = Fault::Kind::Crash;
    else if (kind == "hang")
      f.kind = Fault::Kind::Hang;
    else
      throw Error(ErrorKind::InvalidArgument,
                  "fault '" + item + "' is not <kind>:<glob> with kind flip, flip-once, crash or hang");
    if (colon == std::string::npos || colon + 1 == item.size())
      throw Error(ErrorKind::InvalidArgument, "fault '" + item + "' names no cases: expected " + kind + ":<glob>");
    f.glob = item.substr(colon + 1);
    faults.push_back(std::move(f));
  }
  return faults;
}

std::string encodeResult(const WireResult& r) {
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, "%.6f\t%.9g\t%.9g\t%" PRId64 "\t%016" PRIx64, r.seconds,
                r.outcome.errors.maxAbs, r.outcome.errors.maxRel, r.outcome.errors.maxUlp, r.outcome.hash);
  return oneLine(r.name) + "\t" + statusName(r.outcome.status) + "\t" + numbers + "\t" + oneLine(r.outcome.detail) +
         "\n";
}

std::optional<WireResult> decodeResult(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, '\t')) f.push_back(field);
  if (f.size() == 7) f.emplace_back();  // an empty detail
  if (f.size() != 8) return std::nullopt;
  WireResult r;
  r.name = f[0];
  const auto status = parseStatus(f[1]);
  if (!status) return std::nullopt;
  r.outcome.status = *status;
  try {
    r.seconds = std::stod(f[2]);
    r.outcome.errors.maxAbs = std::stod(f[3]);
    r.outcome.errors.maxRel = std::stod(f[4]);
    r.outcome.errors.maxUlp = std::stoll(f[5]);
    r.outcome.hash = std::stoull(f[6], nullptr, 16);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  r.outcome.detail = f[7];
  return r;
}

int runWorker(const std::vector<ConformanceCase>& cases, const ContextOptions& contextOptions,
              const std::vector<Fault>& faults, int resultFd) {
  std::map<std::string, const ConformanceCase*> byName;
  for (const ConformanceCase& c : cases) byName[c.name] = &c;
  Context context(contextOptions);
  std::string line;
  while (std::getline(std::cin, line)) {
    const size_t tab = line.find('\t');
    const std::string name = line.substr(0, tab);
    const int attempt = tab == std::string::npos ? 1 : std::atoi(line.c_str() + tab + 1);
    WireResult r;
    r.name = name;
    const auto it = byName.find(name);
    const size_t messagesBefore = context.validationMessages().size();
    const auto t0 = std::chrono::steady_clock::now();
    if (it == byName.end()) {
      r.outcome.status = Status::Fail;
      r.outcome.detail = "no case of this name in the worker's list";
    } else {
      try {
        r.outcome = it->second->run(context, tamperFor(faults, name, attempt));
      } catch (const std::exception& e) {
        r.outcome.status = Status::Fail;
        r.outcome.detail = std::string("the case threw: ") + e.what();
      }
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto messages = context.validationMessages();
    if (messages.size() > messagesBefore && r.outcome.status == Status::Pass) {
      r.outcome.status = Status::Fail;
      r.outcome.detail = std::to_string(messages.size() - messagesBefore) +
                         " validation messages, the first: " + messages[messagesBefore];
    }
    writeAll(resultFd, encodeResult(r));
  }
  return 0;
}

}  // namespace cogstereo::conformance
