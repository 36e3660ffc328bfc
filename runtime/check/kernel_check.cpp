#include "check/kernel_check.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "cogstereo/error.hpp"
#include "graph/half_float.hpp"
#include "ops/reference.hpp"
#include "vk/device_info.hpp"
#include "vk/device_profile.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::check {

namespace {

HostTensor exactData(Shape shape, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> halves(-4, 4);
  HostTensor t(shape);
  for (float& v : t.data) v = static_cast<float>(halves(rng)) * 0.5f;
  return t;
}

HostTensor randomData(Shape shape, uint32_t seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  HostTensor t(shape);
  for (float& v : t.data) v = u(rng);
  return t;
}

HostTensor roundedToHalf(HostTensor t) {
  for (float& v : t.data) v = graph::halfToFloat(graph::floatToHalf(v));
  return t;
}

// What an fp16 run is held to: the case's rtol and fp16OfRange (fp16ArithmeticOfRange with fp16
// arithmetic) of each output's range.
Rule fp16Rule(const KernelCase& kc, bool arithmetic) {
  return {{arithmetic ? kc.fp16ArithmeticOfRange : kc.fp16OfRange, kc.rule.tolerance.rtol}, true, false, false};
}

// The per-run checks of one case under one fill and variant; "" when all hold.
std::string failures(const CaseGraph& cg, const Rule& rule, bool roundsLikeRef,
                     const std::map<std::string, HostTensor>& want, const std::map<std::string, HostTensor>& got,
                     Comparison& worst) {
  std::string out;
  const bool mustEqual = cg.fill() == Fill::Exact ? rule.exactEqual : rule.equalWithoutFma && roundsLikeRef;
  for (const std::string& name : cg.compared()) {
    const HostTensor &g = got.at(name), &w = want.at(name);
    if (!(g.shape == w.shape)) {
      out += name + ": shape " + g.shape.str() + ", the reference's " + w.shape.str() + "; ";
      continue;
    }
    Tolerance tol = rule.tolerance;
    if (rule.atolOfRange) {
      double range = 0.0;
      for (float v : w.data) range = std::max(range, static_cast<double>(std::fabs(v)));
      tol.atol *= range;
    }
    const Comparison cmp = compare(g, w, tol);
    worst.maxAbs = std::max(worst.maxAbs, cmp.maxAbs);
    worst.maxRel = std::max(worst.maxRel, cmp.maxRel);
    worst.maxUlp = std::max(worst.maxUlp, cmp.maxUlp);
    if (cmp.violations != 0) out += name + " outside the tolerance: " + cmp.str() + "; ";
    const int64_t unequal = mustEqual ? mismatches(g, w) : 0;
    if (unequal != 0) out += name + ": " + std::to_string(unequal) + " elements differ from the reference; ";
  }
  for (const std::string& name : cg.probes())
    if (!allFinite(got.at(name))) out += name + " is not finite: a padding lane was left unwritten; ";
  return out;
}

}  // namespace

HostTensor CaseGraph::data(Shape shape, float lo, float hi) {
  const uint32_t seed = nextSeed_++;
  HostTensor t = fill_ == Fill::Exact ? exactData(shape, seed) : randomData(shape, seed, lo, hi);
  return precision_ == Precision::FP16 ? roundedToHalf(std::move(t)) : t;
}

TensorRef CaseGraph::input(const std::string& name, Shape shape, float lo, float hi) {
  const TensorRef raw = input(name, data(shape, lo, hi));
  return precision_ == Precision::FP16 ? graph.activation(raw, {}, name + ".as_fp16") : raw;
}

TensorRef CaseGraph::input(const std::string& name, HostTensor value) {
  const TensorRef t = graph.input(name, value.shape);
  inputs_[name] = std::move(value);
  return t;
}

TensorRef CaseGraph::constant(const std::string& name, Shape shape, float lo, float hi) {
  return graph.constant(name, data(shape, lo, hi));
}

void CaseGraph::output(const std::string& name, TensorRef t) {
  if (precision_ == Precision::FP16) t = graph.activation(t, {}, name + ".as_fp32");
  graph.output(name, t);
  compared_.push_back(name);
  const Shape s = graph.shape(t);
  if (s.c % 4 == 0) return;
  const std::string probe = name + ".probe";
  Shape ones{1, s.c, 1, 1};
  const TensorRef weights = graph.constant(probe + ".ones", HostTensor(ones, 1.0f));
  graph.output(probe, s.d > 1 ? graph.conv3d(t, weights, std::nullopt, {}, {}, probe)
                              : graph.conv2d(t, weights, std::nullopt, {}, {}, probe));
  probes_.push_back(probe);
}

std::vector<Variant> sharedMemoryVariants(CompileOptions base) {
  CompileOptions direct = base, shared = base;
  direct.useSharedMemory = false;
  shared.useSharedMemory = true;
  return {{"direct", direct}, {"shared", shared}};
}

double fp16SumOfRange(int64_t k) { return std::max(1.0 / 128, 2.0 * std::sqrt(static_cast<double>(k)) * 0x1p-11); }

bool roundsLikeReference(const DeviceInfo& device) { return vk::isLavapipe(device); }

std::string runLabel(const KernelCase& kc, Fill fill, const Variant& v, TensorReads reads) {
  return kc.name + " [" + (fill == Fill::Exact ? "exact" : "random") + ", " + v.name +
         (reads == TensorReads::StorageBuffers ? ", storage reads"
          : reads == TensorReads::TexelBuffers ? ", texel reads"
                                               : "") +
         "]";
}

std::vector<Variant> variantsOf(const KernelCase& kc, Fill fill) {
  std::vector<Variant> all = kc.variants;
  if (fill != kc.fills.back()) return all;
  Variant fp16{"fp16", kc.variants.front().options, kc.variants.front().unsupported};
  fp16.options.precision = Precision::FP16;
  fp16.options.fp16Arithmetic = false;  // fp16 storage alone, under a GPU profile as well
  const auto first = fp16.unsupported;
  fp16.unsupported = [first](const DeviceInfo& device) -> std::string {
    if (!device.rgba16fUniformTexelBuffer) return "the device cannot read R16G16B16A16_SFLOAT texel buffers";
    return first ? first(device) : "";
  };
  const auto fp16Unsupported = fp16.unsupported;
  all.push_back(std::move(fp16));
  if (!kc.fp16Arithmetic) return all;
  for (const Variant& v : kc.variants) {
    Variant arith{"fp16 arithmetic, " + v.name, v.options, {}};
    arith.options.precision = Precision::FP16;
    arith.options.fp16Arithmetic = true;
    const auto first = v.unsupported;
    arith.unsupported = [first, fp16Unsupported](const DeviceInfo& device) -> std::string {
      if (!device.shaderFloat16) return "the device has no shaderFloat16";
      if (!vk::shaderBuilt(vk::Shader::conv_gemm_f16)) return "this build's glslang could not compile conv_gemm_f16";
      if (const std::string why = fp16Unsupported(device); !why.empty()) return why;
      return first ? first(device) : "";
    };
    all.push_back(std::move(arith));
  }
  return all;
}

PreparedFill prepareFill(const KernelCase& kc, Fill fill, Precision precision) {
  PreparedFill p{CaseGraph(fill, precision), {}};
  kc.build(p.graph);
  p.want = ops::referenceRun(p.graph.graph, p.graph.inputs());
  return p;
}

CaseResult runKernelVariant(Context& context, const KernelCase& kc, const PreparedFill& prepared, const Variant& v,
                            TensorReads reads, const Tamper& tamper) {
  CaseResult r;
  const CaseGraph& cg = prepared.graph;
  r.label = runLabel(kc, cg.fill(), v, reads);
  CompileOptions options = v.options;
  options.poisonMemory = true;
  options.tensorReads = reads;
  if (v.unsupported) {
    const DeviceInfo planned = vk::profiledDevice(context.device(), vk::effectiveProfile(options.deviceProfile));
    r.skipped = v.unsupported(planned);
    r.variantUnsupported = !r.skipped.empty();
    if (r.variantUnsupported) return r;
  }
  try {
    Executor exec(context, cg.graph, options);
    auto got = exec.run(cg.inputs());
    if (tamper) tamper(got);
    std::map<std::string, HostTensor> compared;
    for (const std::string& name : cg.compared()) compared[name] = got.at(name);
    r.outputHash = outputHash(compared);
    const bool fp16 = options.precision == Precision::FP16;
    if (fp16 != (cg.precision() == Precision::FP16))
      throw Error(ErrorKind::InvalidArgument, "the fill was prepared for another precision than the variant's");
    r.detail = failures(cg, fp16 ? fp16Rule(kc, options.fp16Arithmetic.value_or(false)) : kc.rule,
                        roundsLikeReference(context.device()), prepared.want, got, r.worst);
    r.passed = r.detail.empty();
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Unsupported)
      r.skipped = e.what();
    else
      r.detail = std::string("the run failed: ") + e.what();
  }
  return r;
}

std::vector<CaseResult> runKernelCase(Context& context, const KernelCase& kc, const std::vector<TensorReads>& reads) {
  std::vector<CaseResult> results;
  for (Fill fill : kc.fills) {
    const PreparedFill fp32 = prepareFill(kc, fill);
    std::optional<PreparedFill> fp16;  // prepared for the fp16 variant
    for (const Variant& v : variantsOf(kc, fill)) {
      const bool half = v.options.precision == Precision::FP16;
      if (half && !fp16) fp16.emplace(prepareFill(kc, fill, Precision::FP16));
      for (TensorReads path : reads)
        if (!half || path == reads.front())
          results.push_back(runKernelVariant(context, kc, half ? *fp16 : fp32, v, path));
    }
  }
  return results;
}

uint64_t outputHash(const std::map<std::string, HostTensor>& outputs) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis and prime
  const auto mix = [&](const void* bytes, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(bytes)[i]) * 1099511628211ull;
  };
  for (const auto& [name, t] : outputs) {
    mix(name.data(), name.size());
    const int64_t dims[5] = {t.shape.n, t.shape.c, t.shape.d, t.shape.h, t.shape.w};
    mix(dims, sizeof dims);
    mix(t.data.data(), t.data.size() * sizeof(float));
  }
  return h;
}

}  // namespace cogstereo::check
