#include "ops/dispatch_builder.hpp"

#include <bit>

#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"

namespace cogstereo::ops {

namespace {
std::string aType(vk::ScalarType t) {
  return (t == vk::ScalarType::Int ? "an " : "a ") + std::string(vk::scalarTypeName(t));
}

// Splits a 1-D workgroup count into x * y within the device's x limit (the kernel recombines).
void foldGroups(uint64_t groups, const DeviceInfo& device, uint32_t out[3], const std::string& node) {
  const uint64_t maxX = device.maxComputeWorkGroupCount[0];
  const uint64_t x = groups < maxX ? groups : maxX;
  const uint64_t y = (groups + x - 1) / x;
  if (y > device.maxComputeWorkGroupCount[1])
    throw Error(ErrorKind::Unsupported,
                node + ": " + std::to_string(groups) + " workgroups exceed the device's dispatch limits");
  out[0] = static_cast<uint32_t>(x ? x : 1);
  out[1] = static_cast<uint32_t>(y ? y : 1);
  out[2] = 1;
}
}  // namespace

KernelBinding tensor(int id) { return {KernelBinding::Source::Tensor, id}; }
KernelBinding prepared(int index) { return {KernelBinding::Source::Prepared, index}; }
KernelBinding scratch(int index) { return {KernelBinding::Source::Scratch, index}; }

DispatchBuilder::DispatchBuilder(vk::Shader shader, std::string node)
    : shader_(vk::shaderInterface(shader)), node_(std::move(node)) {
  d_.pipeline.shader = shader;
  d_.pipeline.bindings = shader_.bindings;
  d_.pipeline.pushBytes = shader_.pushBytes;
  d_.push.assign(shader_.pushBytes / 4, 0);
  pushSet_.assign(shader_.push.size(), false);
  uint32_t specWords = 0;
  for (const auto& s : shader_.spec) specWords = std::max(specWords, s.id + 1);
  d_.pipeline.spec.assign(specWords, 0);
  for (const auto& s : shader_.spec) d_.pipeline.spec[s.id] = s.defaultBits;
}

void DispatchBuilder::fail(const std::string& what) const {
  throw Error(ErrorKind::InvalidArgument, node_ + ": shader '" + shader_.shader + "' " + what);
}

uint32_t DispatchBuilder::checkedBits(const std::string& what, vk::ScalarType type, int64_t value) const {
  const bool fits = type == vk::ScalarType::Int    ? value >= INT32_MIN && value <= INT32_MAX
                    : type == vk::ScalarType::Uint ? value >= 0 && value <= UINT32_MAX
                    : type == vk::ScalarType::Bool ? value == 0 || value == 1
                                                   : false;
  if (!fits) fail(what + " is " + aType(type) + "; " + std::to_string(value) + " does not fit it");
  return static_cast<uint32_t>(value);
}

const vk::ShaderInterface::SpecConstant& DispatchBuilder::specConstant(std::string_view name, bool floating) const {
  const auto* s = shader_.findSpec(name);
  if (!s) fail("has no specialization constant '" + std::string(name) + "' (it has: " + shader_.specNames() + ")");
  if ((s->type == vk::ScalarType::Float) != floating)
    fail("specialization constant '" + s->name + "' is " + aType(s->type) + ", not what was given");
  return *s;
}

const vk::ShaderInterface::PushMember& DispatchBuilder::member(std::string_view name, bool floating,
                                                               uint32_t components) {
  const auto* m = shader_.findPush(name);
  if (!m) fail("has no push constant '" + std::string(name) + "' (it has: " + shader_.pushNames() + ")");
  const size_t index = static_cast<size_t>(m - shader_.push.data());
  if (pushSet_[index]) fail("push constant '" + m->name + "' is set twice");
  if ((m->type == vk::ScalarType::Float) != floating || m->components != components)
    fail("push constant '" + m->name + "' is " + aType(m->type) +
         (m->components > 1 ? " vector of " + std::to_string(m->components) : std::string()) + ", not what was given");
  pushSet_[index] = true;
  return *m;
}

void DispatchBuilder::setSpec(const Named& v) {
  const bool floating = std::holds_alternative<float>(v.value);
  const auto& s = specConstant(v.name, floating);
  d_.pipeline.spec[s.id] =
      floating ? std::bit_cast<uint32_t>(std::get<float>(v.value))
               : checkedBits("specialization constant '" + s.name + "'", s.type, std::get<int64_t>(v.value));
}

void DispatchBuilder::setPush(const Named& v) {
  const bool floating = std::holds_alternative<float>(v.value);
  const auto& m = member(v.name, floating, 1);
  d_.push[m.offset / 4] = floating ? std::bit_cast<uint32_t>(std::get<float>(v.value))
                                   : checkedBits("push constant '" + m.name + "'", m.type, std::get<int64_t>(v.value));
}

DispatchBuilder& DispatchBuilder::spec(std::initializer_list<Named> values) {
  for (const Named& v : values) setSpec(v);
  return *this;
}

DispatchBuilder& DispatchBuilder::push(std::initializer_list<Named> values) {
  for (const Named& v : values) setPush(v);
  return *this;
}

DispatchBuilder& DispatchBuilder::push(std::string_view name, std::span<const int32_t> vector) {
  const auto& m = member(name, false, static_cast<uint32_t>(vector.size()));
  for (size_t i = 0; i < vector.size(); ++i)
    d_.push[m.offset / 4 + i] = checkedBits("push constant '" + m.name + "'", m.type, vector[i]);
  return *this;
}

DispatchBuilder& DispatchBuilder::bind(KernelBinding b, bool write) {
  const size_t at = d_.bindings.size();
  if (at >= shader_.bindings.size())
    fail("has " + std::to_string(shader_.bindings.size()) + " bindings; a binding " + std::to_string(at) +
         " was given");
  if (write && shader_.bindings[at] != vk::BindingType::StorageBuffer)
    fail("binding " + std::to_string(at) + " is a texel buffer, which kernels only read");
  b.write = write;
  d_.bindings.push_back(b);
  return *this;
}

DispatchBuilder& DispatchBuilder::read(KernelBinding b) { return bind(b, false); }
DispatchBuilder& DispatchBuilder::write(KernelBinding b) { return bind(b, true); }

DispatchBuilder& DispatchBuilder::groups(uint32_t x, uint32_t y, uint32_t z) {
  d_.groups[0] = x;
  d_.groups[1] = y;
  d_.groups[2] = z;
  return *this;
}

DispatchBuilder& DispatchBuilder::foldedGroups(uint64_t groups, const DeviceInfo& device, uint32_t z) {
  foldGroups(groups, device, d_.groups, node_);
  d_.groups[2] = z;
  return push({{"groupsX", d_.groups[0]}});
}

DispatchBuilder& DispatchBuilder::invocations(int64_t items, uint32_t localSize, const DeviceInfo& device) {
  return spec({{"local_size_x", localSize}}).foldedGroups(ceilDiv(items, localSize), device);
}

DispatchBuilder& DispatchBuilder::texelBlocks(int64_t total, const DeviceInfo& device) {
  constexpr uint32_t kLocalSize = 128, kPerInvocation = 8;
  return spec({{"local_size_x", kLocalSize}, {"PER_INVOCATION", kPerInvocation}})
      .push({{"total", total}})
      .foldedGroups(ceilDiv(total, kLocalSize * kPerInvocation), device);
}

DispatchBuilder& DispatchBuilder::tiledGroups(int64_t mTiles, int64_t yGroups, int64_t batches,
                                              const DeviceInfo& device) {
  const int64_t zFold = ceilDiv(mTiles, device.maxComputeWorkGroupCount[0]);
  groups(static_cast<uint32_t>(ceilDiv(mTiles, zFold)), static_cast<uint32_t>(yGroups),
         static_cast<uint32_t>(batches * zFold));
  checkGroups(node_, d_.groups, device);
  return push({{"zFold", zFold}});
}

KernelDispatch DispatchBuilder::build() const {
  if (d_.bindings.size() != shader_.bindings.size())
    fail("has " + std::to_string(shader_.bindings.size()) + " bindings; " + std::to_string(d_.bindings.size()) +
         " were given");
  for (size_t i = 0; i < pushSet_.size(); ++i)
    if (!pushSet_[i]) fail("push constant '" + shader_.push[i].name + "' was not set");
  return d_;
}

}  // namespace cogstereo::ops
