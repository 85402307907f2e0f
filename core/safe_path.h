// Names and paths that come from outside data (dataset.yaml, traverse.yaml, sweep YAMLs):
// a name that becomes a folder or a figure title must be a plain safe name, and a path
// resolved from outside data must stay under its root (symlinks resolved).
#pragma once

#include <filesystem>
#include <string>

namespace janus {

// The constraint on names, as printed in errors.
inline constexpr const char* kSafeNameConstraint =
    "1-128 characters of A-Z a-z 0-9 . _ + -, not starting with '.' or '-'";

// True when `name` is 1-128 characters of [A-Za-z0-9._+-], does not start with '.' or
// '-' (so never '.', '..' or a hidden file) and contains no path separator.
bool IsSafeName(const std::string& name);
// InputError "<where>: <what> '<name>' is not a safe name. Violated constraint: ..."
// (control characters in the name are printed escaped).
void CheckSafeName(const std::string& name, const std::string& where, const std::string& what);
// `name` with every character outside the safe set replaced by '_' (for imports that
// take names from foreign folder names); "unnamed" when nothing is left.
std::string SanitizeName(const std::string& name);

// The absolute, symlink-resolved form of `path` (which may not exist yet: its deepest
// existing ancestor is resolved). InputError naming `what` when `path`, resolved, is not
// `root` or below it.
std::filesystem::path CheckInside(const std::filesystem::path& root,
                                  const std::filesystem::path& path, const std::string& what);

// The constraint on an output path given in a file (a sweep YAML's `output:`), as
// printed in errors.
inline constexpr const char* kOutputPathConstraint =
    "a path without '..' components (relative paths resolve against the current directory)";

// InputError "<where>: <what> '<path>' ... Violated constraint: ..." when `path` is empty
// or, if `from_file`, has a '..' component (a path from a file may not climb out of where
// it says: the rule names obey; a path typed on the command line may), or exists and is
// not a folder (a file, a FIFO, a device): `path` is a folder janus writes into.
void CheckOutputFolder(const std::filesystem::path& path, const std::string& where,
                       const std::string& what, bool from_file);
// The same for an output file: empty, or existing as anything but a regular file (a
// folder, a FIFO, a device), is an InputError.
void CheckOutputFile(const std::filesystem::path& path, const std::string& where,
                     const std::string& what);

// InputError when `path` exists and is not a regular file (a FIFO, a device, a socket
// or a folder), so a reader never blocks on it or reads an endless device.
void CheckRegularFileIfExists(const std::filesystem::path& path);

}  // namespace janus
