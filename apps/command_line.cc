#include "apps/command_line.h"

namespace janus::apps {
namespace {
std::string& Stored() {
  static std::string s;
  return s;
}
}  // namespace

std::string ShellQuote(const std::string& arg) {
  const bool plain = !arg.empty() && arg.find_first_not_of(
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./:,@%") == std::string::npos;
  if (plain) return arg;
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void SetInvokedCommandLine(int argc, const char* const* argv) {
  std::string s = "janus";
  for (int i = 1; i < argc; ++i) s += " " + ShellQuote(argv[i]);
  Stored() = s;
}

const std::string& InvokedCommandLine() { return Stored(); }

}  // namespace janus::apps
