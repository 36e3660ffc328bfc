// A small SPIR-V reader for the interface of our compute shaders: names, decorations, types,
// specialization constants and the variables of set 0. Opcodes and enums from the SPIR-V 1.3
// specification (the vulkan1.1 target glslangValidator builds for).
#include "vk/shader_interface.hpp"

#include <algorithm>
#include <map>
#include <optional>

#include "cogstereo/error.hpp"

namespace cogstereo::vk {

namespace {

enum Op : uint32_t {
  OpName = 5,
  OpMemberName = 6,
  OpTypeBool = 20,
  OpTypeInt = 21,
  OpTypeFloat = 22,
  OpTypeVector = 23,
  OpTypeImage = 25,
  OpTypeSampledImage = 27,
  OpTypeRuntimeArray = 29,
  OpTypeStruct = 30,
  OpTypePointer = 32,
  OpSpecConstantTrue = 48,
  OpSpecConstantFalse = 49,
  OpSpecConstant = 50,
  OpSpecConstantComposite = 51,
  OpVariable = 59,
  OpDecorate = 71,
  OpMemberDecorate = 72,
};
enum Decoration : uint32_t {
  Block = 2,
  BufferBlock = 3,
  SpecId = 1,
  BuiltIn = 11,
  Binding = 33,
  DescriptorSet = 34,
  Offset = 35
};
enum StorageClass : uint32_t { UniformConstant = 0, Uniform = 2, PushConstant = 9, StorageBuffer = 12 };
constexpr uint32_t kBuiltInWorkgroupSize = 25, kDimBuffer = 5, kMagic = 0x07230203;

struct Type {
  uint32_t op = 0;
  std::vector<uint32_t> operands;  // the instruction's words after the result id
};

std::string literalString(std::span<const uint32_t> words) {
  std::string s;
  for (uint32_t w : words)
    for (int b = 0; b < 4; ++b) {
      const char c = static_cast<char>((w >> (8 * b)) & 0xff);
      if (c == '\0') return s;
      s += c;
    }
  return s;
}

class Reader {
 public:
  Reader(std::string_view shader, std::span<const uint32_t> words) : shader_(shader) {
    if (words.size() < 5 || words[0] != kMagic) fail("not SPIR-V");
    for (size_t at = 5; at < words.size();) {
      const uint32_t count = words[at] >> 16, op = words[at] & 0xffff;
      if (count == 0 || at + count > words.size()) fail("truncated instruction at word " + std::to_string(at));
      read(op, words.subspan(at + 1, count - 1));
      at += count;
    }
  }

  ShaderInterface interface() const {
    ShaderInterface si;
    si.shader = shader_;
    for (const auto& [id, value] : specValues_) {
      auto specId = decoration(id, SpecId);
      if (!specId) continue;
      si.spec.push_back({specName(id), *specId, scalar(value.type), value.bits});
    }
    std::sort(si.spec.begin(), si.spec.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    for (const auto& [id, var] : variables_) {
      const Type& ptr = type(var.pointerType);
      const uint32_t pointee = ptr.operands.at(1);
      if (var.storage == PushConstant) {
        readPush(pointee, si);
      } else if (var.storage == UniformConstant || var.storage == StorageBuffer || var.storage == Uniform) {
        if (decoration(id, DescriptorSet).value_or(0) != 0) fail("uses a descriptor set other than 0");
        const auto binding = decoration(id, Binding);
        if (!binding) fail("has a resource without a binding number");
        if (si.bindings.size() <= *binding) si.bindings.resize(*binding + 1, BindingType(-1));
        const BindingType kind = bindingType(var.storage, pointee);
        // A binding declared twice is an fp32 and an fp16 view of one buffer (tensor_io.glsl).
        if (si.bindings[*binding] != BindingType(-1) && si.bindings[*binding] != kind)
          fail("declares binding " + std::to_string(*binding) + " twice, as different kinds of resource");
        si.bindings[*binding] = kind;
      }
    }
    for (size_t b = 0; b < si.bindings.size(); ++b)
      if (si.bindings[b] == BindingType(-1)) fail("skips binding " + std::to_string(b));
    si.halfCapable.assign(si.bindings.size(), false);
    for (const auto& s : si.spec) {
      if (s.id < kHalfSpecBase) continue;
      const uint32_t b = s.id - kHalfSpecBase;
      if (b >= si.bindings.size() || s.type != ScalarType::Bool || !s.name.ends_with("_HALF"))
        fail("has specialization constant '" + s.name + "' at id " + std::to_string(s.id) + "; ids from " +
             std::to_string(kHalfSpecBase) + " on are the bindings' bool NAME_HALF flags (tensor_io.glsl)");
      si.halfCapable[b] = true;
    }
    return si;
  }

 private:
  struct SpecValue {
    uint32_t type = 0, bits = 0;
  };
  struct Variable {
    uint32_t pointerType = 0, storage = 0;
  };

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::Unsupported, "shader '" + shader_ + "' " + what);
  }

  void read(uint32_t op, std::span<const uint32_t> w) {
    switch (op) {
      case OpName:
        names_[w[0]] = literalString(w.subspan(1));
        break;
      case OpMemberName:
        memberNames_[{w[0], w[1]}] = literalString(w.subspan(2));
        break;
      case OpDecorate:
        decorations_[{w[0], w[1]}] = w.size() > 2 ? w[2] : 0;
        break;
      case OpMemberDecorate:
        if (w[2] == Offset) memberOffsets_[{w[0], w[1]}] = w[3];
        break;
      case OpTypeBool:
      case OpTypeInt:
      case OpTypeFloat:
      case OpTypeVector:
      case OpTypeImage:
      case OpTypeSampledImage:
      case OpTypeRuntimeArray:
      case OpTypeStruct:
      case OpTypePointer:
        types_[w[0]] = {op, {w.begin() + 1, w.end()}};
        break;
      case OpSpecConstantTrue:
      case OpSpecConstantFalse:
        specValues_[w[1]] = {w[0], op == OpSpecConstantTrue ? 1u : 0u};
        break;
      case OpSpecConstant:
        specValues_[w[1]] = {w[0], w[2]};
        break;
      case OpSpecConstantComposite:
        if (decoration(w[1], BuiltIn) == kBuiltInWorkgroupSize)
          for (size_t k = 2; k < w.size() && k < 5; ++k) workgroupSizeParts_[w[k]] = static_cast<int>(k - 2);
        break;
      case OpVariable:
        variables_[w[1]] = {w[0], w[2]};
        break;
      default:
        break;
    }
  }

  std::optional<uint32_t> decoration(uint32_t id, uint32_t what) const {
    auto it = decorations_.find({id, what});
    if (it == decorations_.end()) return std::nullopt;
    return it->second;
  }

  const Type& type(uint32_t id) const {
    auto it = types_.find(id);
    if (it == types_.end()) fail("refers to an undeclared type %" + std::to_string(id));
    return it->second;
  }

  std::string specName(uint32_t id) const {
    if (auto part = workgroupSizeParts_.find(id); part != workgroupSizeParts_.end())
      return std::string("local_size_") + "xyz"[part->second];
    auto it = names_.find(id);
    if (it == names_.end() || it->second.empty()) fail("has an unnamed specialization constant %" + std::to_string(id));
    return it->second;
  }

  ScalarType scalar(uint32_t typeId) const {
    const Type& t = type(typeId);
    if (t.op == OpTypeBool) return ScalarType::Bool;
    if (t.op == OpTypeFloat && t.operands.at(0) == 32) return ScalarType::Float;
    if (t.op == OpTypeInt && t.operands.at(0) == 32) return t.operands.at(1) ? ScalarType::Int : ScalarType::Uint;
    fail("has a constant or push member of a type other than 32-bit int, uint, float or bool");
  }

  void readPush(uint32_t structId, ShaderInterface& si) const {
    const Type& s = type(structId);
    if (s.op != OpTypeStruct) fail("has a push-constant block that is not a struct");
    for (uint32_t m = 0; m < s.operands.size(); ++m) {
      ShaderInterface::PushMember member;
      auto name = memberNames_.find({structId, m});
      auto offset = memberOffsets_.find({structId, m});
      if (name == memberNames_.end() || offset == memberOffsets_.end())
        fail("has a push member without name or offset");
      member.name = name->second;
      member.offset = offset->second;
      const Type& t = type(s.operands[m]);
      if (t.op == OpTypeVector) {
        member.type = scalar(t.operands.at(0));
        member.components = t.operands.at(1);
      } else {
        member.type = scalar(s.operands[m]);
      }
      si.pushBytes = std::max(si.pushBytes, member.offset + 4 * member.components);
      si.push.push_back(std::move(member));
    }
    std::sort(si.push.begin(), si.push.end(), [](const auto& a, const auto& b) { return a.offset < b.offset; });
  }

  BindingType bindingType(uint32_t storage, uint32_t pointee) const {
    const Type& t = type(pointee);
    if (storage == UniformConstant && t.op == OpTypeSampledImage && type(t.operands.at(0)).operands.at(1) == kDimBuffer)
      return BindingType::TexelBuffer;
    if (storage == StorageBuffer || (storage == Uniform && decoration(pointee, BufferBlock)))
      return BindingType::StorageBuffer;
    fail("binds a resource that is neither a uniform texel buffer nor a storage buffer");
  }

  std::string shader_;
  std::map<uint32_t, std::string> names_;
  std::map<std::pair<uint32_t, uint32_t>, std::string> memberNames_;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> decorations_, memberOffsets_;
  std::map<uint32_t, Type> types_;
  std::map<uint32_t, SpecValue> specValues_;
  std::map<uint32_t, int> workgroupSizeParts_;
  std::map<uint32_t, Variable> variables_;
};

std::string joinNames(const auto& items) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : ", ") + item.name;
  return s.empty() ? "none" : s;
}

}  // namespace

const char* scalarTypeName(ScalarType t) {
  switch (t) {
    case ScalarType::Int:
      return "int";
    case ScalarType::Uint:
      return "uint";
    case ScalarType::Float:
      return "float";
    case ScalarType::Bool:
      return "bool";
  }
  return "?";
}

const ShaderInterface::SpecConstant* ShaderInterface::findSpec(std::string_view name) const {
  for (const auto& s : spec)
    if (s.name == name) return &s;
  return nullptr;
}

const ShaderInterface::PushMember* ShaderInterface::findPush(std::string_view name) const {
  for (const auto& m : push)
    if (m.name == name) return &m;
  return nullptr;
}

std::string ShaderInterface::specNames() const { return joinNames(spec); }
std::string ShaderInterface::pushNames() const { return joinNames(push); }

ShaderInterface reflectShader(std::string_view shader, std::span<const uint32_t> spirv) {
  return Reader(shader, spirv).interface();
}

}  // namespace cogstereo::vk
