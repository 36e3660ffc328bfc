#pragma once
// Command-line options of one command: "--name value" and "--flag", each declared with its
// help text, so unknown options, missing values and bad numbers are errors that say so.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cogstereo::cli {

class Args {
 public:
  Args(std::string command, std::string summary) : command_(std::move(command)), summary_(std::move(summary)) {}

  Args& option(const std::string& name, const std::string& value, const std::string& help, bool required = false);
  Args& flag(const std::string& name, const std::string& help);

  // Throws UsageError on a problem; returns false when --help was asked (usage printed).
  bool parse(int argc, char** argv, int first);

  std::optional<std::string> get(const std::string& name) const;
  std::string value(const std::string& name) const;  // a required option
  bool has(const std::string& name) const;
  // An integer option within [lo, hi], or `fallback` when absent.
  long long integer(const std::string& name, long long fallback, long long lo, long long hi) const;
  // A finite number option, or nothing when absent.
  std::optional<double> number(const std::string& name) const;
  std::string usage() const;

 private:
  struct Spec {
    std::string name, value, help;
    bool isFlag = false, required = false;
  };
  const Spec* find(const std::string& name) const;

  std::string command_, summary_;
  std::vector<Spec> specs_;
  std::map<std::string, std::string> values_;
};

struct UsageError {
  std::string message;
};

}  // namespace cogstereo::cli
