#include "conformance/status.hpp"

namespace cogstereo::conformance {

const char* statusName(Status s) {
  switch (s) {
    case Status::Pass:
      return "Pass";
    case Status::Fail:
      return "Fail";
    case Status::Crash:
      return "Crash";
    case Status::Timeout:
      return "Timeout";
    case Status::Skip:
      return "Skip";
    case Status::Flake:
      return "Flake";
    case Status::ExpectedFail:
      return "ExpectedFail";
    case Status::UnexpectedPass:
      return "UnexpectedPass";
  }
  return "?";
}

std::optional<Status> parseStatus(std::string_view name) {
  for (Status s : kAllStatuses)
    if (name == statusName(s)) return s;
  return std::nullopt;
}

bool isFailure(Status s) { return s == Status::Fail || s == Status::Crash || s == Status::Timeout; }

bool isUnexpected(Status s) { return isFailure(s) || s == Status::UnexpectedPass; }

}  // namespace cogstereo::conformance
