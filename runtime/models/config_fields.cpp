#include "models/config_fields.hpp"

#include "cogstereo/error.hpp"

namespace cogstereo::models {

int64_t intField(const json::Value& config, const std::string& key, const std::string& path) {
  const json::Value* f = config.find(key);
  if (!f || !f->isInteger)
    throw Error(ErrorKind::InvalidArgument, "weights '" + path + "': config has no integer '" + key + "'");
  return f->integer;
}

std::vector<int64_t> intList(const json::Value& config, const std::string& key, const std::string& path) {
  const json::Value* list = config.find(key);
  if (!list || list->type != json::Value::Type::Array)
    throw Error(ErrorKind::InvalidArgument, "weights '" + path + "': config has no list '" + key + "'");
  std::vector<int64_t> out;
  for (const json::Value& e : list->array) {
    if (!e.isInteger)
      throw Error(ErrorKind::InvalidArgument, "weights '" + path + "': config list '" + key + "' holds a non-integer");
    out.push_back(e.integer);
  }
  return out;
}

namespace {

const json::Value& typedField(const json::Value& config, const std::string& key, json::Value::Type type,
                              const char* what, const std::string& path) {
  const json::Value* f = config.find(key);
  if (!f || f->type != type)
    throw Error(ErrorKind::InvalidArgument, "weights '" + path + "': config has no " + what + " '" + key + "'");
  return *f;
}

}  // namespace

double numberField(const json::Value& config, const std::string& key, const std::string& path) {
  return typedField(config, key, json::Value::Type::Number, "number", path).number;
}

bool boolField(const json::Value& config, const std::string& key, const std::string& path) {
  return typedField(config, key, json::Value::Type::Bool, "true/false", path).boolean;
}

const std::string& stringField(const json::Value& config, const std::string& key, const std::string& path) {
  return typedField(config, key, json::Value::Type::String, "string", path).string;
}

bool eitherField(const json::Value& config, const std::string& key, const std::string& path, const std::string& a,
                 const std::string& b, const std::string& section) {
  const std::string& v = stringField(config, key, path);
  if (v != a && v != b)
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + path + "': " + section + key + " is '" + v + "', expected '" + a + "' or '" + b + "'");
  return v == b;
}

const json::Value& objectField(const json::Value& config, const std::string& key, const std::string& path) {
  return typedField(config, key, json::Value::Type::Object, "object", path);
}

}  // namespace cogstereo::models
