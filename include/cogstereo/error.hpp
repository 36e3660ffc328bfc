#pragma once
// Every failure the library reports is a cogstereo::Error whose message names the offending
// value and what was expected; callers catch one type.
#include <stdexcept>
#include <string>

namespace cogstereo {

enum class ErrorKind {
  InvalidArgument,  // a caller passed a value outside what the API accepts
  Unsupported,      // the device or build lacks something the request needs
  OutOfMemory,      // a host or device allocation failed
  Io,               // a file could not be read or written
  Vulkan,           // the driver returned an unexpected error
  DeviceLost,       // the device was lost or did not finish within the GPU timeout: make a new Context
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace cogstereo
