// Status and Expected<T>: how every library function in sq reports failure.
//
// The library never prints and never exits. A function that can fail returns a Status (or an
// Expected<T> holding either a value or a non-ok Status); the tools map the StatusCode to the exit
// codes of docs/design.md (see ExitCodeFor in tools/common/cli.h). Exceptions thrown by wrapped
// libraries (yaml-cpp, nlohmann-json, OpenCV, PCL I/O) are caught at the library boundary and turned
// into a Status with context ("robot/icub.yaml: hands.right.ellipsoid.size: expected 3 numbers").
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace sq {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // a caller's option or parameter is out of range (tools: exit 2)
  kInvalidInput,     // a file or document is unreadable, malformed or unusable (tools: exit 3)
  kSolverFailure,    // the optimiser could not produce a valid result (tools: exit 4)
  kInfeasible,       // the problem has no feasible solution, e.g. no reachable grasp (exit 4)
  kIoError,          // an output could not be written (tools: exit 5)
  kInternal,         // a bug: an invariant of the library did not hold (tools: exit 1)
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "context: message", for adding the file name or the field path on the way up.
  Status WithContext(const std::string& context) const {
    if (ok()) return *this;
    return Status(code_, context + ": " + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status InvalidInput(std::string m) { return {StatusCode::kInvalidInput, std::move(m)}; }
inline Status SolverFailure(std::string m) { return {StatusCode::kSolverFailure, std::move(m)}; }
inline Status Infeasible(std::string m) { return {StatusCode::kInfeasible, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// Either a T or a non-ok Status (C++17 has no std::expected).
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}  // NOLINT: implicit on purpose
  Expected(Status status) : data_(std::move(status)) {  // NOLINT
    assert(!std::get<Status>(data_).ok() && "Expected<T> built from an ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  // The error; Status::Ok() when a value is held.
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(data_); }

  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace sq

// Propagate a non-ok Status from an expression returning Status.
#define SQ_RETURN_IF_ERROR(expr)          \
  do {                                    \
    ::sq::Status sq_status_ = (expr);     \
    if (!sq_status_.ok()) return sq_status_; \
  } while (0)
