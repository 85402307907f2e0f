#include "tests/test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/dataset.h"
#include "core/rng.h"

namespace fs = std::filesystem;

namespace janus::testing_util {

TempDir::TempDir() {
  std::string templ = (fs::temp_directory_path() / "janus_test_XXXXXX").string();
  char* p = ::mkdtemp(templ.data());
  path_ = p ? fs::path(p) : fs::path(templ);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void WriteDatasetHeader(const fs::path& root, const std::string& traverse, int frames,
                        const std::string& name, const std::string& condition,
                        const std::vector<std::string>& cameras) {
  DatasetWriter w(root);
  DatasetInfo info;
  info.name = name;
  info.traverses = {traverse};
  w.WriteInfo(info);
  TraverseInfo t;
  t.name = traverse;
  t.condition = condition;
  t.num_frames = frames;
  t.cameras = cameras;
  w.WriteTraverse(t);
}

std::string JanusBinary() {
  const char* b = std::getenv("JANUS_BINARY");
  return b ? b : "janus";
}

fs::path SourceDir() {
  const char* s = std::getenv("JANUS_SOURCE_DIR");
  return s ? fs::path(s) : fs::current_path();
}

fs::path SharedDir() {
  const fs::path p = SourceDir().parent_path() / "shared";
  return fs::is_directory(p) ? p : fs::path();
}

CommandResult RunJanus(const std::string& args) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out", err = tmp.path() / "err";
  const std::string cmd = JanusBinary() + " " + args + " >" + out.string() + " 2>" + err.string();
  CommandResult r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace janus::testing_util
