#include <unistd.h>

#include <fstream>

#include "fuzz/fuzz_target.h"

namespace fs = std::filesystem;

namespace janus::fuzz {

namespace {
// The scratch folder, removed when the process exits normally.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("janus_fuzz." + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
}  // namespace

const fs::path& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir;
}

fs::path WriteScratch(const std::string& name, const std::string& bytes) {
  const fs::path p = ScratchDir() / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(),
                                                             static_cast<std::streamsize>(bytes.size()));
  return p;
}

}  // namespace janus::fuzz
