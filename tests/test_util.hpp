#pragma once
// Shared test helpers: the process-wide Context (validation on), random and exact-arithmetic
// tensors, the comparison rules of check/compare.hpp, and the runner of an op's kernel cases.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "check/kernel_cases.hpp"
#include "cogstereo/cogstereo.hpp"
#include "ops/ops.hpp"
#include "vk/device_info.hpp"
#include "vk/shader_interface.hpp"

namespace testutil {

using namespace cogstereo;

// The Context every test shares: validation layer on; main.cpp fails the run on any message.
Context& context();

inline HostTensor randomTensor(Shape s, uint32_t seed, float lo = -1.0f, float hi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

// Small integers and halves: every product and partial sum is exact in fp32, so any
// summation order gives the same bits (uVkCompute's trick).
inline HostTensor exactTensor(Shape s, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(-4, 4);
  HostTensor t(s);
  for (float& v : t.data) v = static_cast<float>(u(rng)) * 0.5f;
  return t;
}

using check::allFinite;
using check::compare;
using check::Comparison;
using check::mismatches;
using check::sameBits;
using check::Tolerance;

// Compiles with NaN-poisoned memory, so unwritten outputs show up as violations.
inline CompileOptions poisoned() {
  CompileOptions o;
  o.poisonMemory = true;
  return o;
}

// A 1x1 convolution that sums the channels of t. Its weights are zero on t's padding lanes, so
// NaN left there (poisoned memory a kernel did not overwrite) makes its output NaN: a check
// that the kernel writing t keeps the padding lanes zero.
inline TensorRef paddingProbe(Graph& g, TensorRef t, const std::string& name) {
  const int64_t c = g.shape(t).c;
  return g.conv2d(t, g.constant(name + ".ones", HostTensor({1, c, 1, 1}, 1.0f)), std::nullopt, {}, {}, name);
}

// The read paths kernel cases run under: the device's choice, then the storage-read shaders as
// well, unless COGSTEREO_TEST_READS=auto. CI's SwiftShader pass sets it: the storage-read
// variants are the same SPIR-V on every driver and run in the lavapipe passes, and the second
// driver's check is of the kernels it would choose itself, in about half the time.
inline std::vector<TensorReads> testedReads() {
  const char* only = std::getenv("COGSTEREO_TEST_READS");
  if (only && std::string(only) == "auto") return {TensorReads::Auto};
  return {TensorReads::Auto, TensorReads::StorageBuffers};
}

// Whether kernel cases run under their last fill alone (COGSTEREO_TEST_FILLS=last): CI's
// SwiftShader pass sets it. The last fill is the random one where a case has two, the one its
// fp16 variant runs under; the exact fill's bit-for-bit check is the lavapipe passes', where the
// references round as the driver does, and the second driver's tolerance check of random data
// sees the same indexing and boundary mistakes.
inline bool lastFillOnly() {
  const char* fills = std::getenv("COGSTEREO_TEST_FILLS");
  return fills && std::string(fills) == "last";
}

// Runs every kernel case of op (runtime/ops/<op>_cases.cpp), each fill and variant a check, under
// testedReads().
inline void checkKernelCases(OpKind op) {
  auto cases = check::kernelCases(op);
  REQUIRE(!cases.empty());
  if (lastFillOnly())
    for (check::KernelCase& kc : cases) kc.fills = {kc.fills.back()};
  for (const check::KernelCase& kc : cases)
    for (const check::CaseResult& r : check::runKernelCase(context(), kc, testedReads())) {
      CAPTURE(r.label);
      // A variant whose kernel the planned device cannot run (gemm_subgroup under a GPU profile)
      // is skipped; the runtime refusing a case (ErrorKind::Unsupported) fails it here, since
      // every case fits the drivers and profiles CI runs.
      if (r.variantUnsupported) {
        MESSAGE(r.label << " skipped: " << r.skipped);
        continue;
      }
      CHECK_MESSAGE(r.skipped.empty(), "the device refused the case: " << r.skipped);
      CHECK_MESSAGE(r.passed, r.detail);
    }
}

// A specialization constant of a planned dispatch, by the name its shader gives it.
inline uint32_t specValue(const ops::KernelDispatch& d, std::string_view name) {
  for (const auto& s : vk::shaderInterface(d.pipeline.shader).spec)
    if (s.name == name) return d.pipeline.spec[s.id];
  FAIL("no specialization constant " << name);
  return 0;
}

// The message of the cogstereo::Error that f throws; "" when it throws none.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The message of the error f throws, checked to be of kind; "" when it throws none.
inline std::string errorOfKind(ErrorKind kind, const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    CHECK(e.kind() == kind);
    return e.what();
  }
  return "";
}

inline bool isLavapipe() { return vk::isLavapipe(context().device()); }

}  // namespace testutil
