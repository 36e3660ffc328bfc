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
  explicit CaseGraph(Fill fill) : fill_(fill) {}

  Graph graph;
  Fill fill() const { return fill_; }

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

// A CompileOptions variant a case runs under; poisonMemory is always set.
struct Variant {
  std::string name;
  CompileOptions options;
};

struct KernelCase {
  std::string name;
  std::function<void(CaseGraph&)> build;
  Rule rule = {};
  std::vector<Fill> fills = {Fill::Exact, Fill::Random};
  std::vector<Variant> variants = {{"default", {}}};
};

// The variants the shared-memory kernels need: forced off, then on, over base.
std::vector<Variant> sharedMemoryVariants(CompileOptions base = {});

// One run of a case: its fill and variant, and what failed.
struct CaseResult {
  std::string label;  // "<case> [exact, shared]", "<case> [random, default, storage reads]"
  bool passed = false;
  std::string detail;
};

// Whether the driver rounds a*b + c twice, as the references do, so that random data give the
// reference's bits: lavapipe's LLVM back end is built without FMA contraction.
bool roundsLikeReference(const DeviceInfo& device);

// Every fill and variant of the case, each under every read path in `reads` (TensorReads::Auto
// alone: what the device would choose; add StorageBuffers to cover the storage-read shaders on a
// device whose texel buffers are large enough for the case).
std::vector<CaseResult> runKernelCase(Context& context, const KernelCase& kernelCase,
                                      const std::vector<TensorReads>& reads = {TensorReads::Auto});

}  // namespace cogstereo::check
