#include "core/safe_path.h"

#include <cstdio>

#include "core/error.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

bool SafeChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         c == '.' || c == '_' || c == '+' || c == '-';
}

// The name with control and non-ASCII bytes written as \xNN (one readable line).
std::string Printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

bool IsSafeName(const std::string& name) {
  if (name.empty() || name.size() > 128 || name[0] == '.' || name[0] == '-') return false;
  for (char c : name)
    if (!SafeChar(c)) return false;
  return true;
}

void CheckSafeName(const std::string& name, const std::string& where, const std::string& what) {
  if (!IsSafeName(name))
    JANUS_INPUT_ERROR(where << ": " << what << " '" << Printable(name.substr(0, 200))
                            << "' is not a safe name. Violated constraint: "
                            << kSafeNameConstraint);
}

std::string SanitizeName(const std::string& name) {
  std::string out;
  for (char c : name) out += SafeChar(c) ? c : '_';
  while (!out.empty() && (out[0] == '.' || out[0] == '-')) out.erase(0, 1);
  if (out.size() > 128) out.resize(128);
  return out.empty() ? "unnamed" : out;
}

fs::path CheckInside(const fs::path& root, const fs::path& path, const std::string& what) {
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(fs::absolute(root), ec);
  if (ec) JANUS_INPUT_ERROR(root.string() << ": cannot resolve (" << ec.message() << ")");
  const fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) JANUS_INPUT_ERROR(path.string() << ": cannot resolve (" << ec.message() << ")");
  auto ri = r.begin(), pi = p.begin();
  for (; ri != r.end() && !ri->empty(); ++ri, ++pi)
    if (pi == p.end() || *ri != *pi)
      JANUS_INPUT_ERROR(path.string() << ": " << what << " resolves to " << p.string()
                                      << ", outside " << r.string()
                                      << ". Violated constraint: stays under its root "
                                         "(symlinks resolved)");
  return p;
}

namespace {

// What `s` is, for errors.
const char* Kind(const fs::file_status& s) {
  return fs::is_directory(s)                                   ? "a folder"
         : fs::is_regular_file(s)                              ? "a file"
         : fs::is_fifo(s)                                      ? "a FIFO"
         : fs::is_socket(s)                                    ? "a socket"
         : fs::is_block_file(s) || fs::is_character_file(s) ? "a device"
                                                               : "not a regular file";
}

}  // namespace

void CheckOutputFolder(const fs::path& path, const std::string& where, const std::string& what,
                       bool from_file) {
  const std::string p = Printable(path.string().substr(0, 400));
  if (path.empty())
    JANUS_INPUT_ERROR(where << ": " << what << " is empty. Violated constraint: a folder path");
  if (from_file)
    for (const auto& c : path)
      if (c == "..")
        JANUS_INPUT_ERROR(where << ": " << what << " '" << p
                                << "' climbs with '..'. Violated constraint: "
                                << kOutputPathConstraint);
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (!ec && fs::exists(s) && !fs::is_directory(s))
    JANUS_INPUT_ERROR(where << ": " << what << " '" << p << "' is " << Kind(s)
                            << ". Violated constraint: a folder (or absent)");
}

void CheckOutputFile(const fs::path& path, const std::string& where, const std::string& what) {
  const std::string p = Printable(path.string().substr(0, 400));
  if (path.empty())
    JANUS_INPUT_ERROR(where << ": " << what << " is empty. Violated constraint: a file path");
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (!ec && fs::exists(s) && !fs::is_regular_file(s))
    JANUS_INPUT_ERROR(where << ": " << what << " '" << p << "' is " << Kind(s)
                            << ". Violated constraint: a regular file (or absent)");
}

void CheckRegularFileIfExists(const fs::path& path) {
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (ec || !fs::exists(s)) return;
  if (!fs::is_regular_file(s))
    JANUS_INPUT_ERROR(path.string() << ": is "
                                    << (fs::is_directory(s)   ? "a folder"
                                        : fs::is_fifo(s)      ? "a FIFO"
                                        : fs::is_socket(s)    ? "a socket"
                                        : fs::is_block_file(s) || fs::is_character_file(s)
                                            ? "a device"
                                            : "not a regular file")
                                    << ". Violated constraint: a regular file");
}

}  // namespace janus
