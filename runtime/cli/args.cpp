#include "cli/args.hpp"

#include <cmath>
#include <cstdio>

namespace cogstereo::cli {

Args& Args::option(const std::string& name, const std::string& value, const std::string& help, bool required) {
  specs_.push_back({name, value, help, false, required});
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, true, false});
  return *this;
}

const Args::Spec* Args::find(const std::string& name) const {
  for (const Spec& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

bool Args::parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) != 0) throw UsageError{"unexpected argument '" + a + "'"};
    const Spec* s = find(a.substr(2));
    if (!s) throw UsageError{"unknown option '" + a + "' for '" + command_ + "'"};
    if (s->isFlag) {
      values_[s->name] = "1";
      continue;
    }
    if (i + 1 >= argc) throw UsageError{a + " needs a value (" + s->value + ")"};
    values_[s->name] = argv[++i];
  }
  for (const Spec& s : specs_)
    if (s.required && !values_.count(s.name)) throw UsageError{"missing --" + s.name + " " + s.value};
  return true;
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::value(const std::string& name) const {
  auto v = get(name);
  if (!v) throw UsageError{"missing --" + name};
  return *v;
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

long long Args::integer(const std::string& name, long long fallback, long long lo, long long hi) const {
  auto v = get(name);
  if (!v) return fallback;
  size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(*v, &used);
  } catch (...) {
    used = 0;
  }
  if (used != v->size() || v->empty()) throw UsageError{"--" + name + " must be an integer, got '" + *v + "'"};
  if (n < lo || n > hi)
    throw UsageError{"--" + name + " must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " +
                     *v};
  return n;
}

std::optional<double> Args::number(const std::string& name) const {
  auto v = get(name);
  if (!v) return std::nullopt;
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(*v, &used);
  } catch (...) {
    used = 0;
  }
  if (used != v->size() || v->empty() || !std::isfinite(x))
    throw UsageError{"--" + name + " must be a number, got '" + *v + "'"};
  return x;
}

std::string Args::usage() const {
  std::string u = "usage: cogstereo " + command_;
  for (const Spec& s : specs_)
    if (s.required) u += " --" + s.name + " " + s.value;
  u += " [options]\n\n" + summary_ + "\n\noptions:\n";
  for (const Spec& s : specs_) {
    std::string left = "  --" + s.name + (s.isFlag ? "" : " " + s.value);
    left.resize(std::max<size_t>(left.size() + 2, 28), ' ');
    u += left + s.help + (s.required ? " (required)" : "") + "\n";
  }
  return u + "  --help                    this text\n";
}

}  // namespace cogstereo::cli
