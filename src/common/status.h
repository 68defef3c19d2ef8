// Status and StatusOr: how CMAP reports a runtime failure as a value.
//
// A runtime failure is anything caused by data (a file, a DDS sample, a
// measurement from another robot): it is returned, never thrown, never aborts.
// Programmer errors (a broken invariant) are CHECKed instead.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace cmap {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the input is malformed or violates a documented precondition
  kNotFound,         // a referenced file, vertex or robot does not exist
  kFailedPrecondition,
  kIoError,
  kInternal,
  kCancelled,  // stopped on request before it finished
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "INVALID_ARGUMENT: <message>", or "OK".
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status FailedPrecondition(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
inline Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }

// The reason a refusal names: validators and wire conversions start their
// messages with it, "non_finite_point: chunk b1 point 3". Its leading [a-z_]+
// word when a ':' follows it, else "invalid". What rejection counts are keyed by.
std::string RefusalReason(const std::string& message);

// Either a value or a non-OK status. Accessing value() of a failed StatusOr is
// a programmer error.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT
    assert(!status_.ok() && "StatusOr built from an OK status without a value");
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { assert(ok()); return *value_; }
  T& value() & { assert(ok()); return *value_; }
  T&& value() && { assert(ok()); return std::move(*value_); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace cmap

// Returns early from the enclosing function when `expr` is not OK.
#define CMAP_RETURN_IF_ERROR(expr)              \
  do {                                          \
    ::cmap::Status cmap_status_ = (expr);       \
    if (!cmap_status_.ok()) return cmap_status_; \
  } while (0)
