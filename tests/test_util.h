// Helpers shared by tests: temporary folders, running the janus binary, locating ../shared.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace janus::testing_util {

// A fresh empty folder under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Path of the built janus CLI (JANUS_BINARY, set by ctest).
std::string JanusBinary();
// The repository root (JANUS_SOURCE_DIR, set by ctest).
std::filesystem::path SourceDir();
// ../shared next to the repository root, or "" when absent.
std::filesystem::path SharedDir();

// Writes dataset.yaml (dataset `name`, the one traverse) and <traverse>/traverse.yaml
// (`frames` frames declared, `cameras`, `condition`; "" = none) at `root`: the header of
// the small hand-made datasets of the tests, which then write their own poses and frames.
void WriteDatasetHeader(const std::filesystem::path& root, const std::string& traverse, int frames,
                        const std::string& name = "", const std::string& condition = "",
                        const std::vector<std::string>& cameras = {"front"});

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `janus <args>` (args are passed to /bin/sh, quote as needed).
CommandResult RunJanus(const std::string& args);

}  // namespace janus::testing_util
