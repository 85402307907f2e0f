// Errors and invariants shared by every layer.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace janus {

// Bad input from a user (a malformed file, a missing frame, an out-of-range value).
// The message names the file, the key or line, and the violated constraint.
// The CLI prints it as one line and exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure that is not the user's input (I/O failure, a child process failing).
// The CLI prints it as one line and exits with code 1.
class Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An option field that violates its constraint, thrown by Options::Check().
// Loaders catch it to prepend the file:line of the offending key.
class OptionViolation : public InputError {
 public:
  OptionViolation(std::string type, std::string field, std::string value,
                  std::string constraint);
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

namespace internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* expr,
                              const std::string& message);
template <typename T>
std::string OptionValueString(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace internal

}  // namespace janus

// Internal invariant: aborts with file:line when violated (a bug, never bad input).
#define JANUS_CHECK(cond)                                              \
  do {                                                                 \
    if (!(cond)) ::janus::internal::CheckFailed(__FILE__, __LINE__, #cond, ""); \
  } while (0)
#define JANUS_CHECK_MSG(cond, msg)                                     \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::ostringstream janus_check_stream_;                          \
      janus_check_stream_ << msg;                                      \
      ::janus::internal::CheckFailed(__FILE__, __LINE__, #cond,        \
                                     janus_check_stream_.str());       \
    }                                                                  \
  } while (0)

// Use inside an options struct's Check(): throws OptionViolation naming
// Type::field, its value and the constraint, e.g.
//   JANUS_CHECK_OPTION(Seq2SingleOptions, depth_threshold_m, depth_threshold_m > 0);
// -> "Seq2SingleOptions::depth_threshold_m = -3. Violated constraint: depth_threshold_m > 0"
#define JANUS_CHECK_OPTION(Type, field, cond)                                     \
  do {                                                                            \
    if (!(cond))                                                                  \
      throw ::janus::OptionViolation(#Type, #field,                               \
                                     ::janus::internal::OptionValueString(field), \
                                     #cond);                                      \
  } while (0)

// Throws InputError with a streamed message: JANUS_INPUT_ERROR(path << ": bad");
#define JANUS_INPUT_ERROR(msg)                       \
  do {                                               \
    std::ostringstream janus_err_stream_;            \
    janus_err_stream_ << msg;                        \
    throw ::janus::InputError(janus_err_stream_.str()); \
  } while (0)
#define JANUS_FAILURE(msg)                           \
  do {                                               \
    std::ostringstream janus_err_stream_;            \
    janus_err_stream_ << msg;                        \
    throw ::janus::Failure(janus_err_stream_.str()); \
  } while (0)
