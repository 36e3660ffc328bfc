#pragma once
// A small strict JSON parser for safetensors headers: objects, arrays, strings, numbers,
// true/false/null. Rejects trailing data, duplicate object keys and nesting past a limit,
// and reports the byte offset of the first error. And the one string quoting the writers use.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cogstereo::json {

struct Member;

struct Value {
  enum class Type { Null, Bool, Number, String, Array, Object };
  Type type = Type::Null;
  bool boolean = false;
  double number = 0.0;
  bool isInteger = false;  // the literal had no fraction or exponent
  int64_t integer = 0;     // valid when isInteger and it fits
  std::string string;
  std::vector<Value> array;
  // A vector of a declared-only type is standard C++17; std::pair<std::string, Value> here would
  // need Value complete, which GCC's library lets pass and Clang's instantiation rejects.
  std::vector<Member> object;  // in file order

  const Value* find(std::string_view key) const;
};

struct Member {
  std::string key;
  Value value;
};

// Throws cogstereo::Error (InvalidArgument) with "offset N: what was wrong".
Value parse(std::string_view text);

// s as a JSON string literal: quoted, with '"' and '\' escaped and control characters as \u00XX.
std::string quote(std::string_view s);

}  // namespace cogstereo::json
