#include "bench/soak.hpp"

#include <unistd.h>

#include <chrono>
#include <fstream>

#include "check/compare.hpp"
#include "vk/allocator.hpp"
#include "vk/context_impl.hpp"

namespace cogstereo::bench {

MemorySample sampleMemory(Context& ctx) {
  MemorySample m;
  uint64_t pages = 0, resident = 0;
  if (std::ifstream("/proc/self/statm") >> pages >> resident)
    m.rssBytes = resident * static_cast<uint64_t>(sysconf(_SC_PAGESIZE));
  const vk::Allocator::Stats s = ctx.impl().allocator->stats();
  m.deviceReserved = s.reservedBytes;
  m.deviceUsed = s.usedBytes;
  return m;
}

SoakResult runSoak(Context& ctx, const SoakOptions& o) {
  using clock = std::chrono::steady_clock;
  const TempDir scratch("soak");
  const RunWeights w = runWeights(o.model, o.weights, scratch);
  SoakResult r;
  r.model = w.model;
  r.device = ctx.device().name;
  r.runs = o.runs;
  r.cycles = o.cycles;
  r.start = sampleMemory(ctx);
  HostTensor first;
  {
    Network net(ctx, w, o.shape, {});
    first = net.run();
    r.afterCompile = sampleMemory(ctx);
    const auto t0 = clock::now();
    for (int i = 0; i < o.runs; ++i)
      if (!check::sameBits(net.run(), first)) ++r.mismatches;
    r.msPerRun = std::chrono::duration<double, std::milli>(clock::now() - t0).count() / std::max(o.runs, 1);
    r.afterRuns = sampleMemory(ctx);
  }
  const auto t1 = clock::now();
  for (int i = 0; i < o.cycles; ++i) {  // compile, run once, destroy
    {
      Network net(ctx, w, o.shape, {});
      if (!check::sameBits(net.run(), first)) ++r.mismatches;
    }
    if (i == 0) r.afterFirstCycle = sampleMemory(ctx);  // what a cycle leaves: later ones must add nothing
  }
  r.msPerCycle = std::chrono::duration<double, std::milli>(clock::now() - t1).count() / std::max(o.cycles, 1);
  r.afterCycles = sampleMemory(ctx);
  return r;
}

void printSoak(std::FILE* out, const SoakResult& r) {
  constexpr double MiB = 1024.0 * 1024.0;
  std::fprintf(out,
               "soak: %s on %s: %d runs on one executor (%.1f ms each), then %d compile/run/destroy cycles "
               "(%.0f ms each)\n",
               r.model.c_str(), r.device.c_str(), r.runs, r.msPerRun, r.cycles, r.msPerCycle);
  std::fprintf(out, "%-16s %12s %18s %14s\n", "", "host RSS MiB", "device reserved MiB", "device used MiB");
  const std::pair<const char*, const MemorySample*> rows[] = {{"start", &r.start},
                                                              {"compiled", &r.afterCompile},
                                                              {"after runs", &r.afterRuns},
                                                              {"after 1 cycle", &r.afterFirstCycle},
                                                              {"after cycles", &r.afterCycles}};
  for (const auto& [name, m] : rows)
    std::fprintf(out, "%-16s %12.1f %18.1f %14.1f\n", name, m->rssBytes / MiB, m->deviceReserved / MiB,
                 m->deviceUsed / MiB);
  std::fprintf(out, "outputs differing from the first run's bits: %d of %d\n", r.mismatches, r.runs + r.cycles);
}

}  // namespace cogstereo::bench
