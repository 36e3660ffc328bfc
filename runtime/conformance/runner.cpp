#include "conformance/runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "cogstereo/error.hpp"
#include "conformance/worker.hpp"

namespace cogstereo::conformance {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct Worker {
  pid_t pid = -1;
  int toWorker = -1, fromWorker = -1;
  std::string log;      // the worker's stdout and stderr
  std::string pending;  // result bytes not yet ending in '\n'
  int current = -1;     // the case it runs, -1 when idle
  Clock::time_point started, deadline;
};

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

Worker spawn(const WorkerSetup& setup, int serial) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
    throw Error(ErrorKind::Io, std::string("cannot create a pipe for a conformance worker: ") + std::strerror(errno));
  Worker w;
  w.log = (fs::temp_directory_path() /
           ("cogstereo_conformance_worker_" + std::to_string(::getpid()) + "_" + std::to_string(serial) + ".log"))
              .string();
  std::vector<std::string> argv = {setup.executable};
  argv.insert(argv.end(), setup.args.begin(), setup.args.end());
  argv.push_back("--result-fd");
  argv.push_back("3");
  std::vector<char*> cargv;
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  // The environment with the overrides, built here: between fork and exec the child may make
  // async-signal-safe calls only (a driver thread of ours could hold the allocator's lock).
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    bool overridden = false;
    for (const auto& [name, value] : setup.env) overridden |= entry.rfind(name + "=", 0) == 0;
    if (!overridden) env.push_back(entry);
  }
  for (const auto& [name, value] : setup.env) env.push_back(name + "=" + value);
  std::vector<char*> cenv;
  for (std::string& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  const int logFd = ::open(w.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (logFd < 0) throw Error(ErrorKind::Io, "cannot create the worker log '" + w.log + "': " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(ErrorKind::Io, std::string("cannot start a conformance worker: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(in[0], 0);
    ::dup2(out[1], 3);
    ::dup2(logFd, 1);
    ::dup2(logFd, 2);
    ::execve(cargv[0], cargv.data(), cenv.data());
    ::_exit(127);
  }
  ::close(logFd);
  ::close(in[0]);
  ::close(out[1]);
  w.pid = pid;
  w.toWorker = in[1];
  w.fromWorker = out[0];
  return w;
}

// The last lines the worker wrote: what a crash said before it happened.
std::string logTail(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.size() > 400) s = "..." + s.substr(s.size() - 400);
  for (char& c : s)
    if (c == '\n' || c == '\t') c = ' ';
  return s;
}

std::string howItEnded(int status) {
  if (WIFSIGNALED(status))
    return "the worker was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) +
           ")";
  if (WIFEXITED(status)) return "the worker exited with status " + std::to_string(WEXITSTATUS(status));
  return "the worker ended";
}

struct Ended {
  std::string how, lastOutput;
};

// Ends the worker (killing it if asked) and removes its log: how it ended and what it said last.
Ended retire(Worker& w, bool kill) {
  closeFd(w.toWorker);
  closeFd(w.fromWorker);
  if (kill) ::kill(w.pid, SIGKILL);
  int status = 0;
  ::waitpid(w.pid, &status, 0);
  w.pid = -1;
  Ended e{howItEnded(status), logTail(w.log)};
  fs::remove(w.log);
  w.pending.clear();
  return e;
}

}  // namespace

std::vector<CaseRun> runInWorkers(const std::vector<const ConformanceCase*>& cases, int attempt,
                                  const WorkerSetup& setup, const std::function<void(int)>& done) {
  ::signal(SIGPIPE, SIG_IGN);  // a worker that died before reading its case: seen on its result pipe
  std::vector<CaseRun> runs(cases.size());
  std::vector<Worker> workers(static_cast<size_t>(std::max(1, setup.jobs)));
  size_t next = 0;
  int finished = 0, serial = 0;
  const auto finish = [&](Worker& w, CaseRun run) {
    runs[static_cast<size_t>(w.current)] = std::move(run);
    w.current = -1;
    if (done) done(++finished);
  };
  while (finished < static_cast<int>(cases.size())) {
    for (Worker& w : workers) {
      if (w.current >= 0 || next >= cases.size()) continue;
      if (w.pid < 0) w = spawn(setup, serial++);
      w.current = static_cast<int>(next++);
      w.started = Clock::now();
      const double limit = setup.timeoutSeconds * cases[static_cast<size_t>(w.current)]->timeoutScale;
      w.deadline = w.started + std::chrono::milliseconds(static_cast<int64_t>(limit * 1000.0));
      const std::string line = cases[static_cast<size_t>(w.current)]->name + "\t" + std::to_string(attempt) + "\n";
      // A worker that died before reading its case is seen below, at the end of its result pipe.
      if (::write(w.toWorker, line.data(), line.size()) < 0) continue;
    }
    std::vector<pollfd> fds;
    std::vector<Worker*> owners;
    Clock::time_point nearest = Clock::time_point::max();
    for (Worker& w : workers)
      if (w.current >= 0) {
        fds.push_back({w.fromWorker, POLLIN, 0});
        owners.push_back(&w);
        nearest = std::min(nearest, w.deadline);
      }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(nearest - Clock::now()).count();
    ::poll(fds.data(), fds.size(), static_cast<int>(std::clamp<int64_t>(wait + 1, 0, 1000)));
    for (size_t i = 0; i < fds.size(); ++i) {
      Worker& w = *owners[i];
      const double seconds = std::chrono::duration<double>(Clock::now() - w.started).count();
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buf[4096];
        const ssize_t n = ::read(w.fromWorker, buf, sizeof buf);
        if (n > 0) {
          w.pending.append(buf, static_cast<size_t>(n));
          const size_t eol = w.pending.find('\n');
          if (eol == std::string::npos) continue;
          const auto r = decodeResult(w.pending.substr(0, eol));
          w.pending.erase(0, eol + 1);
          CaseRun run;
          run.seconds = seconds;
          if (r && r->name == cases[static_cast<size_t>(w.current)]->name) {
            run.outcome = r->outcome;
            run.seconds = r->seconds;
          } else {
            run.outcome.status = Status::Fail;
            run.outcome.detail = "the worker's result line could not be read";
          }
          finish(w, std::move(run));
          continue;
        }
        // The result pipe ended with the case unfinished: the worker crashed.
        const Ended e = retire(w, false);
        CaseRun run;
        run.seconds = seconds;
        run.outcome.status = Status::Crash;
        run.outcome.detail =
            e.how + " while running it" + (e.lastOutput.empty() ? "" : "; its last output: " + e.lastOutput);
        finish(w, std::move(run));
        continue;
      }
      if (Clock::now() >= w.deadline) {
        retire(w, true);
        CaseRun run;
        run.seconds = seconds;
        run.outcome.status = Status::Timeout;
        char limit[64];
        std::snprintf(limit, sizeof limit, "%.0f",
                      setup.timeoutSeconds * cases[static_cast<size_t>(w.current)]->timeoutScale);
        run.outcome.detail = std::string("no result after ") + limit + " s; the worker was killed";
        finish(w, std::move(run));
      }
    }
  }
  for (Worker& w : workers)
    if (w.pid >= 0) retire(w, false);  // its standard input closes: it exits
  return runs;
}

}  // namespace cogstereo::conformance
