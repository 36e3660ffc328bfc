#pragma once
// Kernel checks: each op's cases (runtime/ops/<op>_cases.cpp) are small graphs, each built
// twice — on exact-arithmetic data and on random data — and run under one or more
// CompileOptions variants on NaN-poisoned memory against ops::referenceRun. The op tests run
// these tables; a conformance run on any driver can run the same ones.
//
// Exact data are multiples of 0.5 in [-2, 2]: every product and partial sum of a sum-of-products
// op is exact in fp32, so any summation order gives the reference's values. Random data are
// compared within a tolerance, and on a driver that never fuses a*b + c (lavapipe) element for
// element too, since the kernels sum in the reference's order.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "check/compare.hpp"
#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"

namespace cogstereo::check {

enum class Fill { Exact, Random };

// One case's graph and the data its inputs and constants get under a fill.
class CaseGraph {
 public:
  // Under Precision::FP16 the graph is the one an fp16 run needs to reach the op's kernels in
  // fp16: every drawn value is rounded to fp16 (so the reference sees what the device stores),
  // and an identity activation stands after each drawn input and before each output, since a
  // graph's own inputs and outputs are fp32.
  explicit CaseGraph(Fill fill, Precision precision = Precision::FP32) : fill_(fill), precision_(precision) {}

  Graph graph;
  Fill fill() const { return fill_; }
  Precision precision() const { return precision_; }

  // Exact fill: multiples of 0.5 in [-2, 2]; random fill: uniform in [lo, hi]. Each call draws
  // from its own seed, so a case's data do not depend on the variant it runs under.
  HostTensor data(Shape shape, float lo = -1.0f, float hi = 1.0f);
  TensorRef input(const std::string& name, Shape shape, float lo = -1.0f, float hi = 1.0f);
  // An input with fixed data, the same under both fills (indices, coordinates, masks).
  TensorRef input(const std::string& name, HostTensor value);
  TensorRef constant(const std::string& name, Shape shape, float lo = -1.0f, float hi = 1.0f);

  // An output compared with the reference. When its channels leave padding lanes (C % 4 != 0),
  // a probe — a 1x1 conv summing the channels, with zero weights on the padding lanes — reads
  // it as well: NaN left in a padding lane by a kernel that did not zero it makes the probe NaN.
  void output(const std::string& name, TensorRef t);

  const std::map<std::string, HostTensor>& inputs() const { return inputs_; }
  const std::vector<std::string>& compared() const { return compared_; }
  const std::vector<std::string>& probes() const { return probes_; }

 private:
  Fill fill_;
  Precision precision_;
  uint32_t nextSeed_ = 1;
  std::map<std::string, HostTensor> inputs_;
  std::vector<std::string> compared_, probes_;
};

// What a case's outputs must satisfy.
struct Rule {
  Tolerance tolerance;          // random data, and exact data when exactEqual is false
  bool atolOfRange = false;     // the tolerance's atol is a fraction of the output's max |reference|
  bool exactEqual = true;       // exact data: equal to the reference element for element
  bool equalWithoutFma = true;  // random data on a driver that never fuses: equal as well
};

// A CompileOptions variant a case runs under; poisonMemory is always set. `unsupported` says
// what a device lacks for the variant to run the kernel its name promises ("" when nothing):
// such a run is skipped, not run on another kernel under the variant's name.
struct Variant {
  std::string name;
  CompileOptions options;
  std::function<std::string(const DeviceInfo&)> unsupported;
};

struct KernelCase {
  std::string name;
  std::function<void(CaseGraph&)> build;
  Rule rule = {};
  std::vector<Fill> fills = {Fill::Exact, Fill::Random};
  std::vector<Variant> variants = {{"default", {}, {}}};
  // The fp16 run's outputs lie within this fraction of their range of the reference (on top of
  // rule.tolerance's rtol). The reference sees the same rounded inputs and weights, so what is
  // left is the output's own rounding (2^-11 of a value) and that of intermediates a kernel
  // stores (scratch, prepared layouts). Every case passes the default on lavapipe and
  // SwiftShader; the largest absolute error of the full conformance run is 0.0077.
  double fp16OfRange = 1.0 / 256;
  // The case's kernels have an fp16-arithmetic twin (conv_gemm_f16 and the other GEMMs'): it
  // runs too, under the fp16 variant's fill, held to fp16ArithmeticOfRange instead of
  // fp16OfRange (fp16SumOfRange of the case's sum length).
  bool fp16Arithmetic = false;
  double fp16ArithmeticOfRange = 1.0 / 128;
};

// What fp16 sums of k products are held to, as a fraction of the output's range: each of
// their k additions rounds to fp16, by up to 2^-11 of the partial sum, a random walk of about
// sqrt(k) such steps; twice that, and never under 1/128. (The largest measured on lavapipe,
// k = 384: 0.0084 of the range, against 0.019.)
double fp16SumOfRange(int64_t k);

// The variants a fill runs: the case's, and under its last fill (random data where it has them:
// fp16 rounds exact data's large sums anyway) "fp16" too, the first variant's options with
// Precision::FP16 (skipped on a device that cannot read fp16 texel buffers), and for a case
// with KernelCase::fp16Arithmetic "fp16 arithmetic, NAME" for each of its variants (skipped
// without shaderFloat16).
std::vector<Variant> variantsOf(const KernelCase& kernelCase, Fill fill);

// The variants the shared-memory kernels need: forced off, then on, over base.
std::vector<Variant> sharedMemoryVariants(CompileOptions base = {});

// One run of a case: its fill, variant and read path, and what it found.
struct CaseResult {
  std::string label;  // "<case> [exact, shared]", "<case> [random, default, storage reads]"
  bool passed = false;
  std::string skipped;              // why the run did not happen: the device lacks what it needs; "" when it ran
  bool variantUnsupported = false;  // skipped by the variant's `unsupported`, not refused by the runtime
  std::string detail;               // what failed
  Comparison worst;                 // the largest errors over the compared outputs
  uint64_t outputHash = 0;          // of the compared outputs' bits (outputHash below); 0 when it did not run
};

// Whether the driver rounds a*b + c twice, as the references do, so that random data give the
// reference's bits: lavapipe's LLVM back end is built without FMA contraction.
bool roundsLikeReference(const DeviceInfo& device);

// A case built under one fill, with the reference's outputs: what every run of that fill shares.
struct PreparedFill {
  CaseGraph graph;
  std::map<std::string, HostTensor> want;
};
// The fill's graph for the variant's precision (variant.options.precision).
PreparedFill prepareFill(const KernelCase& kernelCase, Fill fill, Precision precision = Precision::FP32);

// Changes a run's outputs before they are checked: the conformance self-test's injected faults.
using Tamper = std::function<void(std::map<std::string, HostTensor>&)>;

// One run: the prepared fill under one variant and read path. Throws nothing: a run that throws
// is a failed result with the error, one the device cannot take (ErrorKind::Unsupported, or the
// variant's `unsupported`) a skipped one.
CaseResult runKernelVariant(Context& context, const KernelCase& kernelCase, const PreparedFill& prepared,
                            const Variant& variant, TensorReads reads, const Tamper& tamper = {});

// Every fill and variant of the case (variantsOf), each under every read path in `reads` (the fp16
// variant under the first alone: test_precision.cpp holds both read paths to the same bits in
// fp16, and conformance runs it under both) (TensorReads::Auto
// alone: what the device would choose; add StorageBuffers to cover the storage-read shaders on a
// device whose texel buffers are large enough for the case).
std::vector<CaseResult> runKernelCase(Context& context, const KernelCase& kernelCase,
                                      const std::vector<TensorReads>& reads = {TensorReads::Auto});

// "<case> [exact, shared, storage reads]": how a run is named in test output.
std::string runLabel(const KernelCase& kernelCase, Fill fill, const Variant& variant, TensorReads reads);

// A 64-bit FNV-1a hash of the outputs' names, shapes and bits, in map order: two runs whose hashes
// differ differ in some bit. Not a cryptographic hash; it only has to see change.
uint64_t outputHash(const std::map<std::string, HostTensor>& outputs);

}  // namespace cogstereo::check
