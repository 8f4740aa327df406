// Tier-2 errors: expected outcomes of real data (no target found, rays parallel, a point
// behind a camera, a degenerate design). A Status says which and why; StatusOr<T> carries
// either a value or a non-OK Status. Modelled on absl::Status, without the dependency.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "tcpcal/util/check.h"

namespace tcpcal {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the input is malformed or outside its documented range
  kNotFound,         // the thing looked for is absent (no target in an image, a missing file)
  kDegenerate,       // the data cannot determine the answer (parallel rays, collinear motions)
  kNotConverged,     // an iterative method ran out of iterations
  kOutOfRange,       // the answer exists but lies outside the valid domain (behind a camera)
  kIoError,          // a file could not be read or written
  kFailedCheck,      // a quality gate or consistency check did not pass
};

const char* StatusCodeName(StatusCode code);

class Status {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "degenerate: translations are collinear ..." for logs and CLI messages.
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status Degenerate(std::string m) { return {StatusCode::kDegenerate, std::move(m)}; }
inline Status NotConverged(std::string m) { return {StatusCode::kNotConverged, std::move(m)}; }
inline Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status FailedCheck(std::string m) { return {StatusCode::kFailedCheck, std::move(m)}; }

template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}         // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    TCPCAL_CHECK_MSG(!status_.ok(), "StatusOr built from an OK status without a value");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }

  const T& value() const& {
    TCPCAL_CHECK_MSG(ok(), "value() of a failed StatusOr: " << status_.ToString());
    return *value_;
  }
  T& value() & {
    TCPCAL_CHECK_MSG(ok(), "value() of a failed StatusOr: " << status_.ToString());
    return *value_;
  }
  T&& value() && {
    TCPCAL_CHECK_MSG(ok(), "value() of a failed StatusOr: " << status_.ToString());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace tcpcal
