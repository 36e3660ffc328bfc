// The kernel cases as conformance cases: each run of runKernelVariant (one fill, variant, read
// path and device profile) is a case of its own, so a report names exactly what failed.
#include <memory>

#include "check/dispatch_folding_cases.hpp"
#include "check/kernel_cases.hpp"
#include "conformance/cases.hpp"

namespace cogstereo::conformance {

namespace {

struct Named {
  const char* name;
  DeviceProfile profile;
};
constexpr Named kProfiles[] = {
    {"none", DeviceProfile::None}, {"desktop", DeviceProfile::Desktop}, {"mobile", DeviceProfile::Mobile}};

struct NamedReads {
  const char* name;
  TensorReads reads;
};
// Auto: what the device chooses (texel reads where the bindings fit); storage: the storage-read
// variant of every shader, which Auto takes only past maxTexelBufferElements.
constexpr NamedReads kReads[] = {{"auto", TensorReads::Auto}, {"storage", TensorReads::StorageBuffers}};

CaseOutcome outcomeOf(const check::CaseResult& r) {
  CaseOutcome o;
  o.errors = r.worst;
  o.hash = r.outputHash;
  if (!r.skipped.empty()) {
    o.status = Status::Skip;
    o.detail = r.skipped;
  } else if (!r.passed) {
    o.status = Status::Fail;
    o.detail = r.detail;
  }
  return o;
}

// The --quick selection covers every family with few runs: the first case with exact data
// under each variant, the first with random data under its first variant, both with the reads
// the device chooses, and the first exact case again under the mobile profile (the GPU branches).
struct QuickPick {
  int firstExact = -1, firstRandom = -1;
};

QuickPick quickPick(const std::vector<check::KernelCase>& cases) {
  QuickPick q;
  for (int i = 0; i < static_cast<int>(cases.size()); ++i)
    for (check::Fill f : cases[i].fills) {
      int& slot = f == check::Fill::Exact ? q.firstExact : q.firstRandom;
      if (slot < 0) slot = i;
    }
  return q;
}

bool isQuick(const QuickPick& q, int caseIndex, check::Fill fill, size_t variant, TensorReads reads,
             DeviceProfile profile) {
  if (reads != TensorReads::Auto) return false;
  if (fill == check::Fill::Exact && caseIndex == q.firstExact)
    return profile == DeviceProfile::None || (profile == DeviceProfile::Mobile && variant == 0);
  return fill == check::Fill::Random && caseIndex == q.firstRandom && variant == 0 && profile == DeviceProfile::None;
}

void addFamily(std::vector<ConformanceCase>& out, const std::string& family, std::vector<check::KernelCase> cases,
               bool quickFamily) {
  const QuickPick q = quickPick(cases);
  for (int i = 0; i < static_cast<int>(cases.size()); ++i) {
    const auto kc = std::make_shared<const check::KernelCase>(std::move(cases[i]));
    for (check::Fill fill : kc->fills) {
      const auto variants = std::make_shared<const std::vector<check::Variant>>(check::variantsOf(*kc, fill));
      for (size_t v = 0; v < variants->size(); ++v)
        for (const NamedReads& reads : kReads)
          for (const Named& profile : kProfiles) {
            ConformanceCase c;
            c.family = family;
            c.name = family + "." + slug(kc->name) + "." + (fill == check::Fill::Exact ? "exact" : "random") + "." +
                     slug((*variants)[v].name) + "." + reads.name + "." + profile.name;
            // Exact data held to a tolerance (transcendental functions, normalisations) check a tolerance.
            const bool fp16 = (*variants)[v].options.precision == Precision::FP16;
            c.kind =
                fill == check::Fill::Exact && kc->rule.exactEqual && !fp16 ? CheckKind::Exact : CheckKind::Tolerance;
            c.quick = quickFamily && isQuick(q, i, fill, v, reads.reads, profile.profile);
            c.run = [kc, variants, fill, v, r = reads.reads, p = profile.profile](Context& context,
                                                                                  const check::Tamper& tamper) {
              check::Variant variant = (*variants)[v];
              const check::PreparedFill prepared = check::prepareFill(*kc, fill, variant.options.precision);
              variant.options.deviceProfile = p;
              return outcomeOf(check::runKernelVariant(context, *kc, prepared, variant, r, tamper));
            };
            out.push_back(std::move(c));
          }
    }
  }
}

}  // namespace

void addKernelCases(std::vector<ConformanceCase>& out) {
  for (size_t op = 0; op < kOpCount; ++op)
    addFamily(out, opKindName(static_cast<OpKind>(op)), check::kernelCases(static_cast<OpKind>(op)), true);
  // 69 MB tensors: seconds each on a CPU driver, so none of them in --quick.
  addFamily(out, "dispatch_folding", check::dispatchFoldingCases(), false);
}

}  // namespace cogstereo::conformance
