// Expected failures (a malformed file, a missing frame) travel as values with a message a user
// can act on (STYLE rule 6); exceptions are kept for broken callers. C++20 has no
// std::expected, so this is the small subset the project uses.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace rio10 {

struct Error {
  std::string message;  // names the file (and line, value) and says what is wrong
};

template <typename T>
class Expected {
 public:
  Expected(T value) : state_(std::move(value)) {}      // NOLINT: implicit like std::expected
  Expected(Error error) : state_(std::move(error)) {}  // NOLINT

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<0>(Checked()); }
  T& value() & { return std::get<0>(Checked()); }
  T&& value() && { return std::get<0>(std::move(Checked())); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const { return std::get<1>(state_); }
  const std::string& message() const { return error().message; }

 private:
  const std::variant<T, Error>& Checked() const {
    if (!ok()) throw std::logic_error("Expected::value() on an error: " + error().message);
    return state_;
  }
  std::variant<T, Error>& Checked() {
    if (!ok()) throw std::logic_error("Expected::value() on an error: " + error().message);
    return state_;
  }
  std::variant<T, Error> state_;
};

// For operations that return nothing on success.
struct Ok {};
using Status = Expected<Ok>;
inline Status OkStatus() { return Ok{}; }

}  // namespace rio10
