// Status and StatusOr: how every Patchwave function reports failure.
// No exceptions cross the library boundary, so the same code serves native tools and
// the WebAssembly module. A message names the file and the first problem found.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace patchwave {

enum class StatusCode {
  kOk = 0,
  kIoError,          // the file could not be opened, read or written
  kFormatError,      // the bytes do not follow the format they claim
  kInvalidArgument,  // the caller asked for something that makes no sense
  kUnsupported,      // valid input that this build cannot handle
  kTopologyError,    // a mesh whose connectivity a stage refuses (non-manifold, ...)
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status FormatError(std::string m) { return {StatusCode::kFormatError, std::move(m)}; }
inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status TopologyError(std::string m) { return {StatusCode::kTopologyError, std::move(m)}; }

// A value or the Status that explains why there is none.
template <class T>
class StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) { assert(!status_.ok()); }  // NOLINT
  StatusOr(T value) : value_(std::move(value)) {}                                  // NOLINT

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & {
    assert(ok());
    return *value_;
  }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace patchwave

// Early return on failure: PW_RETURN_IF_ERROR(stage(...));
#define PW_RETURN_IF_ERROR(expr)             \
  do {                                       \
    ::patchwave::Status pw_status_ = (expr); \
    if (!pw_status_.ok()) return pw_status_; \
  } while (0)
