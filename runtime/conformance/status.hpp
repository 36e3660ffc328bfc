#pragma once
// A conformance case's result, named as deqp-runner names them so that a driver developer reads
// our reports as theirs: Pass, Fail, Crash, Timeout, Skip (the device lacks a feature or limit
// the case needs), Flake (a rerun disagreed, or the case is on the flakes list), and against a
// baseline of known failures ExpectedFail and UnexpectedPass.
#include <optional>
#include <string_view>

namespace cogstereo::conformance {

enum class Status { Pass, Fail, Crash, Timeout, Skip, Flake, ExpectedFail, UnexpectedPass };
inline constexpr Status kAllStatuses[] = {Status::Pass, Status::Fail,  Status::Crash,        Status::Timeout,
                                          Status::Skip, Status::Flake, Status::ExpectedFail, Status::UnexpectedPass};

const char* statusName(Status status);
std::optional<Status> parseStatus(std::string_view name);
// The case did not give a correct result: Fail, Crash or Timeout.
bool isFailure(Status status);
// What makes a run's exit status non-zero: a failure nobody expected, or an expected one that passed.
bool isUnexpected(Status status);

}  // namespace cogstereo::conformance
