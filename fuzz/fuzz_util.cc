#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>

#include "fuzz/fuzz_target.h"

namespace fs = std::filesystem;

namespace janus::fuzz {

namespace {
// The scratch folder, removed when the process exits normally.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("janus_fuzz." + std::to_string(::getpid()));
  Scratch() {
    fs::create_directories(dir);
    // A run that ended on a finding (libFuzzer exits from its crash handler, without this
    // destructor) left its folder: remove those of processes that no longer exist.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir.parent_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("janus_fuzz.", 0) != 0 || e.path() == dir) continue;
      const std::string pid = name.substr(11);
      if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (::kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
    }
  }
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
