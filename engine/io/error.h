// Expected failures as values: a human message naming the file, line or field and what was
// expected. Broken invariants are bugs and abort (MOJO_CHECK); everything a user can cause returns
// an Error.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace mojo::engine {

class Error {
 public:
  Error() = default;
  explicit Error(std::string message) : message_(std::move(message)) {}

  const std::string& message() const { return message_; }

  // Returns a new error whose message starts with `context` ("reading x.bvh: ...").
  Error withContext(const std::string& context) const { return Error(context + ": " + message_); }

 private:
  std::string message_;
};

// Formats "file:line: message" (line <= 0 omits the line).
Error fileError(const std::string& file, long line, const std::string& message);

// A value or an Error. Accessing the wrong alternative is a bug and aborts.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Expected(Error error) : v_(std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    check();
    return std::get<0>(v_);
  }
  const T& value() const& {
    check();
    return std::get<0>(v_);
  }
  T&& value() && {
    check();
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    if (ok()) {
      std::fprintf(stderr, "mojo: Expected::error() called on a value\n");
      std::abort();
    }
    return std::get<1>(v_);
  }

 private:
  void check() const {
    if (!ok()) {
      std::fprintf(stderr, "mojo: unchecked error: %s\n", std::get<1>(v_).message().c_str());
      std::abort();
    }
  }
  std::variant<T, Error> v_;
};

// Success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit by design
  static Status Ok() { return Status(); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace mojo::engine

// Aborts with file and line when an internal invariant does not hold (a bug, not bad input).
#define MOJO_CHECK(cond)                                                                     \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "mojo: internal check failed at %s:%d: %s\n", __FILE__, __LINE__, \
                   #cond);                                                                   \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

// Propagates an Error out of the enclosing function (which returns Status or Expected<...>).
#define MOJO_RETURN_IF_ERROR(expr) \
  do {                             \
    auto _mojo_status = (expr);    \
    if (!_mojo_status.ok()) {      \
      return _mojo_status.error(); \
    }                              \
  } while (0)

#define MOJO_CONCAT_INNER(a, b) a##b
#define MOJO_CONCAT(a, b) MOJO_CONCAT_INNER(a, b)
// MOJO_ASSIGN_OR_RETURN(auto x, makeX()); declares x from the value or returns the error.
#define MOJO_ASSIGN_OR_RETURN(lhs, expr) \
  MOJO_ASSIGN_OR_RETURN_IMPL(MOJO_CONCAT(_mojo_expected_, __LINE__), lhs, expr)
#define MOJO_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) {                                 \
    return tmp.error();                            \
  }                                                \
  lhs = std::move(tmp).value()
