// Errors as values.
//
// Exceptions never cross the plugin boundary. Every fallible call of a plugin interface returns a
// Status (success or a message) or a Result<T> (a value or a message). Messages are written for the
// person running the tool: say what was wrong and, where it helps, which key or file to change.
// Inside a plugin you may throw; the factory wrapper made by DENSEREWARD_PLUGIN turns an exception
// thrown by a constructor into an error value, but interface methods must catch their own.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace densereward {

class Status {
 public:
  Status() = default;  // success
  static Status ok() { return Status(); }
  static Status error(std::string message) { return Status(std::move(message)); }

  [[nodiscard]] bool is_ok() const { return !message_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  // The message of a failed status; empty for success.
  [[nodiscard]] const std::string& message() const {
    static const std::string empty;
    return message_ ? *message_ : empty;
  }

 private:
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

// A value or an error message. Construct from a T for success, or from Status::error(...).
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status error) : error_(std::move(error)) {  // NOLINT: implicit by design
    if (error_.is_ok()) error_ = Status::error("Result constructed from a success Status");
  }

  [[nodiscard]] bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  [[nodiscard]] const std::string& message() const { return error_.message(); }
  [[nodiscard]] const Status& status() const { return error_; }

  // Access to the value; throws std::logic_error when this holds an error (a programming error).
  T& value() {
    if (!value_) throw std::logic_error("Result::value() on an error: " + error_.message());
    return *value_;
  }
  const T& value() const {
    if (!value_) throw std::logic_error("Result::value() on an error: " + error_.message());
    return *value_;
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }

 private:
  std::optional<T> value_;
  Status error_;
};

}  // namespace densereward
