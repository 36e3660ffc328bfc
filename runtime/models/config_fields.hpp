#pragma once
// Reading a model config (the JSON in a converted file's metadata): each missing or mistyped
// field is an Error naming the field and the file.
#include <cstdint>
#include <string>
#include <vector>

#include "weights/json.hpp"

namespace cogstereo::models {

int64_t intField(const json::Value& config, const std::string& key, const std::string& path);
std::vector<int64_t> intList(const json::Value& config, const std::string& key, const std::string& path);
double numberField(const json::Value& config, const std::string& key, const std::string& path);
bool boolField(const json::Value& config, const std::string& key, const std::string& path);
const std::string& stringField(const json::Value& config, const std::string& key, const std::string& path);
// A string field that must be `a` or `b`: true when it is b. The message names the field as
// `section` + key ("modules.feature").
bool eitherField(const json::Value& config, const std::string& key, const std::string& path, const std::string& a,
                 const std::string& b, const std::string& section);
// The object under `key`.
const json::Value& objectField(const json::Value& config, const std::string& key, const std::string& path);

}  // namespace cogstereo::models
