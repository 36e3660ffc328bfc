// safetensors: 8-byte little-endian header length, a JSON header, then the data section.
// Everything is checked before any tensor is handed out: a truncated or tampered file gives
// an Error naming the file and the offending key, never a read outside the mapping.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "cogstereo/error.hpp"
#include "cogstereo/weights.hpp"
#include "weights/json.hpp"

namespace cogstereo {

namespace {

constexpr uint64_t kMaxHeaderBytes = 100ull << 20;

struct DTypeName {
  const char* name;
  WeightDType type;
  int bytes;
};
constexpr DTypeName kDTypes[] = {{"F64", WeightDType::F64, 8}, {"F32", WeightDType::F32, 4},
                                 {"F16", WeightDType::F16, 2}, {"BF16", WeightDType::BF16, 2},
                                 {"I64", WeightDType::I64, 8}, {"I32", WeightDType::I32, 4},
                                 {"I16", WeightDType::I16, 2}, {"I8", WeightDType::I8, 1},
                                 {"U8", WeightDType::U8, 1},   {"BOOL", WeightDType::Bool, 1}};

float halfToFloat(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16;
  uint32_t exp = (h >> 10) & 0x1f, mant = h & 0x3ffu;
  uint32_t bits;
  if (exp == 0x1f)
    bits = sign | 0x7f800000u | (mant << 13);  // inf / nan
  else if (exp != 0)
    bits = sign | ((exp + 112) << 23) | (mant << 13);
  else if (mant == 0)
    bits = sign;
  else {  // subnormal: normalise
    exp = 113;
    while (!(mant & 0x400u)) {
      mant <<= 1;
      --exp;
    }
    bits = sign | (exp << 23) | ((mant & 0x3ffu) << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

float bf16ToFloat(uint16_t b) {
  const uint32_t bits = static_cast<uint32_t>(b) << 16;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

const char* weightDTypeName(WeightDType t) {
  for (const auto& d : kDTypes)
    if (d.type == t) return d.name;
  return "?";
}

int weightDTypeBytes(WeightDType t) {
  for (const auto& d : kDTypes)
    if (d.type == t) return d.bytes;
  return 0;
}

int64_t WeightInfo::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string shapeString(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

struct WeightStore::Impl {
  std::string path;
  const unsigned char* map = nullptr;
  size_t fileBytes = 0;
  const unsigned char* data = nullptr;  // start of the data section
  uint64_t dataBytes = 0;
  std::vector<WeightInfo> tensors;
  std::map<std::string, std::string> metadata;

  ~Impl() {
    if (map) munmap(const_cast<unsigned char*>(map), fileBytes);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::InvalidArgument, "weights '" + path + "': " + what);
  }
  void open();
  void parseHeader(std::string_view header);
  WeightInfo parseEntry(const std::string& name, const json::Value& v) const;
};

void WeightStore::Impl::open() {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(ErrorKind::Io, "cannot open weights '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(ErrorKind::Io, "weights '" + path + "' is not a regular file");
  }
  fileBytes = static_cast<size_t>(st.st_size);
  if (fileBytes < 8) {
    ::close(fd);
    fail("the file is " + std::to_string(fileBytes) + " bytes, too short for the 8-byte header length");
  }
  void* p = mmap(nullptr, fileBytes, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) throw Error(ErrorKind::Io, "cannot map weights '" + path + "': " + std::strerror(errno));
  map = static_cast<const unsigned char*>(p);

  uint64_t headerBytes = 0;
  for (int i = 7; i >= 0; --i) headerBytes = (headerBytes << 8) | map[i];
  if (headerBytes > kMaxHeaderBytes)
    fail("header length " + std::to_string(headerBytes) + " exceeds the " + std::to_string(kMaxHeaderBytes >> 20) +
         " MiB limit (not a safetensors file?)");
  if (8 + headerBytes > fileBytes)
    fail("header length " + std::to_string(headerBytes) + " runs past the end of the file (" +
         std::to_string(fileBytes) + " bytes): truncated?");
  data = map + 8 + headerBytes;
  dataBytes = fileBytes - 8 - headerBytes;
  parseHeader(std::string_view(reinterpret_cast<const char*>(map + 8), headerBytes));
}

WeightInfo WeightStore::Impl::parseEntry(const std::string& name, const json::Value& v) const {
  auto bad = [&](const std::string& what) { fail("tensor '" + name + "': " + what); };
  if (v.type != json::Value::Type::Object) bad("header entry is not an object");
  WeightInfo info;
  info.name = name;
  const json::Value* dtype = v.find("dtype");
  if (!dtype || dtype->type != json::Value::Type::String) bad("no \"dtype\" string");
  const auto known =
      std::find_if(std::begin(kDTypes), std::end(kDTypes), [&](const DTypeName& d) { return dtype->string == d.name; });
  if (known == std::end(kDTypes)) bad("unknown dtype \"" + dtype->string + "\"");
  info.dtype = known->type;
  const json::Value* shape = v.find("shape");
  if (!shape || shape->type != json::Value::Type::Array) bad("no \"shape\" array");
  int64_t numel = 1;
  for (const json::Value& d : shape->array) {
    if (d.type != json::Value::Type::Number || !d.isInteger || d.integer < 0)
      bad("shape entries must be non-negative integers");
    info.shape.push_back(d.integer);
    if (d.integer && numel > (int64_t(1) << 56) / d.integer)
      bad("shape " + shapeString(info.shape) + "... is too large");
    numel *= d.integer;
  }
  const json::Value* offsets = v.find("data_offsets");
  if (!offsets || offsets->type != json::Value::Type::Array || offsets->array.size() != 2)
    bad("no \"data_offsets\" [begin, end] pair");
  for (const json::Value& o : offsets->array)
    if (o.type != json::Value::Type::Number || !o.isInteger || o.integer < 0)
      bad("data_offsets must be non-negative integers");
  info.begin = static_cast<uint64_t>(offsets->array[0].integer);
  info.end = static_cast<uint64_t>(offsets->array[1].integer);
  if (info.begin > info.end)
    bad("data_offsets [" + std::to_string(info.begin) + ", " + std::to_string(info.end) + "] run backwards");
  if (info.end > dataBytes)
    bad("data_offsets [" + std::to_string(info.begin) + ", " + std::to_string(info.end) +
        "] reach past the data section (" + std::to_string(dataBytes) + " bytes): truncated file?");
  const uint64_t needed = static_cast<uint64_t>(numel) * known->bytes;
  if (info.end - info.begin != needed)
    bad("data_offsets hold " + std::to_string(info.end - info.begin) + " bytes but shape " + shapeString(info.shape) +
        " of " + known->name + " needs " + std::to_string(needed));
  return info;
}

void WeightStore::Impl::parseHeader(std::string_view header) {
  json::Value root;
  try {
    root = json::parse(header);
  } catch (const Error& e) {
    fail(std::string("the header is not valid JSON: ") + e.what());
  }
  if (root.type != json::Value::Type::Object) fail("the header is not a JSON object");
  for (const auto& [name, v] : root.object) {
    if (name == "__metadata__") {
      if (v.type != json::Value::Type::Object) fail("__metadata__ is not an object");
      for (const auto& [k, mv] : v.object) {
        if (mv.type != json::Value::Type::String) fail("__metadata__ entry '" + k + "' is not a string");
        metadata[k] = mv.string;
      }
      continue;
    }
    tensors.push_back(parseEntry(name, v));
  }
  // No two tensors may share bytes: a tampered header could otherwise alias weights.
  std::vector<const WeightInfo*> byOffset;
  for (const auto& t : tensors) byOffset.push_back(&t);
  std::sort(byOffset.begin(), byOffset.end(), [](auto* a, auto* b) { return a->begin < b->begin; });
  for (size_t i = 1; i < byOffset.size(); ++i)
    if (byOffset[i]->begin < byOffset[i - 1]->end && byOffset[i]->end > byOffset[i]->begin)
      fail("tensors '" + byOffset[i - 1]->name + "' [" + std::to_string(byOffset[i - 1]->begin) + ", " +
           std::to_string(byOffset[i - 1]->end) + ") and '" + byOffset[i]->name + "' [" +
           std::to_string(byOffset[i]->begin) + ", " + std::to_string(byOffset[i]->end) + ") overlap");
  std::sort(tensors.begin(), tensors.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
}

WeightStore::WeightStore(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->open();
}
WeightStore::~WeightStore() = default;
WeightStore::WeightStore(WeightStore&&) noexcept = default;
WeightStore& WeightStore::operator=(WeightStore&&) noexcept = default;

const std::string& WeightStore::path() const { return impl_->path; }
const std::map<std::string, std::string>& WeightStore::metadata() const { return impl_->metadata; }
const std::vector<WeightInfo>& WeightStore::tensors() const { return impl_->tensors; }

const std::string& WeightStore::metadataValue(const std::string& key) const {
  auto it = impl_->metadata.find(key);
  if (it == impl_->metadata.end())
    impl_->fail("the metadata has no '" + key + "' entry (not converted by weights/convert.py?)");
  return it->second;
}

const WeightInfo* WeightStore::find(const std::string& name) const {
  auto it = std::lower_bound(impl_->tensors.begin(), impl_->tensors.end(), name,
                             [](const WeightInfo& w, const std::string& n) { return w.name < n; });
  return it != impl_->tensors.end() && it->name == name ? &*it : nullptr;
}

std::vector<float> WeightStore::floats(const std::string& name, const std::vector<int64_t>& shape) const {
  const WeightInfo* w = find(name);
  if (!w) impl_->fail("missing tensor '" + name + "'");
  if (w->shape != shape)
    impl_->fail("tensor '" + name + "' has shape " + shapeString(w->shape) + ", expected " + shapeString(shape));
  const unsigned char* src = impl_->data + w->begin;
  std::vector<float> out(static_cast<size_t>(w->numel()));
  switch (w->dtype) {
    case WeightDType::F32:
      std::memcpy(out.data(), src, out.size() * 4);
      break;
    case WeightDType::F16:
    case WeightDType::BF16:
      for (size_t i = 0; i < out.size(); ++i) {
        uint16_t h;
        std::memcpy(&h, src + 2 * i, 2);
        out[i] = w->dtype == WeightDType::F16 ? halfToFloat(h) : bf16ToFloat(h);
      }
      break;
    default:
      impl_->fail("tensor '" + name + "' is " + weightDTypeName(w->dtype) + ", expected a float type (F32, F16, BF16)");
  }
  return out;
}

HostTensor WeightStore::hostTensor(const std::string& name, const std::vector<int64_t>& shape, Shape as) const {
  std::vector<float> v = floats(name, shape);
  if (static_cast<int64_t>(v.size()) != as.numel())
    impl_->fail("tensor '" + name + "' has " + std::to_string(v.size()) + " values, cannot view as " + as.str());
  return HostTensor(as, std::move(v));
}

std::vector<std::string> WeightStore::validate(const std::vector<ExpectedWeight>& expected) const {
  std::string problems;
  size_t count = 0;
  std::vector<std::string> wanted;
  for (const ExpectedWeight& e : expected) {
    wanted.push_back(e.name);
    const WeightInfo* w = find(e.name);
    std::string p;
    if (!w)
      p = "missing '" + e.name + "' " + shapeString(e.shape);
    else if (w->shape != e.shape)
      p = "'" + e.name + "' has shape " + shapeString(w->shape) + ", expected " + shapeString(e.shape);
    if (p.empty()) continue;
    if (++count <= 10) problems += "\n  " + p;
  }
  if (count) {
    if (count > 10) problems += "\n  ... and " + std::to_string(count - 10) + " more";
    impl_->fail(std::to_string(count) + " tensors do not match the model:" + problems);
  }
  std::sort(wanted.begin(), wanted.end());
  std::vector<std::string> unexpected;
  for (const WeightInfo& w : impl_->tensors)
    if (!std::binary_search(wanted.begin(), wanted.end(), w.name)) unexpected.push_back(w.name);
  return unexpected;
}

}  // namespace cogstereo
