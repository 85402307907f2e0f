#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace janus {

OptionViolation::OptionViolation(std::string type, std::string field, std::string value,
                                 std::string constraint)
    : InputError(type + "::" + field + " = " + value +
                 ". Violated constraint: " + constraint),
      field_(std::move(field)) {}

namespace internal {
void CheckFailed(const char* file, int line, const char* expr, const std::string& message) {
  std::fprintf(stderr, "janus: internal check failed at %s:%d: %s %s\n", file, line, expr,
               message.c_str());
  std::abort();
}
}  // namespace internal

}  // namespace janus
