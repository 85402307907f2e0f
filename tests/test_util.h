// Helpers shared by tests: temporary folders, running the janus binary, locating ../shared.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace janus {
class DatasetWriter;
struct Camera;
}  // namespace janus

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

// The message of the InputError that `f` throws, or `none` when it throws none (any other
// exception propagates): what the hostile-input tests match a file, key and constraint in.
std::string InputErrorOf(const std::function<void()>& f, const std::string& none = "");

// A w x h BGR image of 25 random filled discs (radius `min_radius` to `max_radius` pixels,
// random colours) on a blue-grey ground, the same for the same seed: a textured stand-in
// for a place, distinct per seed.
cv::Mat RandomDiscs(uint64_t seed, int w, int h, int min_radius, int max_radius);

// Writes <traverse>/traverse.yaml through `w`: `frames` frames, the one camera "front", and
// with a `camera` its calib.yaml (mounted at the vehicle origin).
void WriteFrontTraverse(DatasetWriter& w, const std::string& traverse, int frames, const Camera* camera = nullptr);

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `janus <args>` (args are passed to /bin/sh, quote as needed).
CommandResult RunJanus(const std::string& args);
// The shell command line of `janus <args>`: the binary, and for the subcommands that draw
// with VTK in an OpenGL context (generate, render, sweep, paper) `env ASAN_OPTIONS=...` with
// leak detection off before it (so that `exec` takes it too). Mesa's driver is unloaded at
// exit and leaves LeakSanitizer reports whose stacks lie wholly in that unloaded module
// (cmake/JanusHelpers.cmake OPENGL_LEAKS, docs/reliability.md): this way only those children
// go unchecked for leaks under a sanitizer build, not the test or its other janus
// processes. (Without sanitizers nothing reads the variable.)
std::string JanusCommand(const std::string& args);

}  // namespace janus::testing_util
