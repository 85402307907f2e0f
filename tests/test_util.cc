#include "tests/test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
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

void WriteFrontTraverse(DatasetWriter& w, const std::string& traverse, int frames, const Camera* camera) {
  TraverseInfo t;
  t.name = traverse;
  t.num_frames = frames;
  t.cameras = {"front"};
  w.WriteTraverse(t);
  if (!camera) return;
  MountedCamera mc;
  mc.name = "front";
  mc.camera = *camera;
  w.WriteCalib(traverse, mc);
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

std::string JanusCommand(const std::string& args) {
  std::istringstream words(args);
  std::string w;
  while (words >> w && w[0] == '-') {
  }
  const bool draws = w == "generate" || w == "render" || w == "sweep" || w == "paper";
  return (draws ? "env ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 " : "") + JanusBinary() + " " + args;
}

CommandResult RunJanus(const std::string& args) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out", err = tmp.path() / "err";
  const std::string cmd = JanusCommand(args) + " >" + out.string() + " 2>" + err.string();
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

std::string InputErrorOf(const std::function<void()>& f, const std::string& none) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return none;
}

cv::Mat RandomDiscs(uint64_t seed, int w, int h, int min_radius, int max_radius) {
  Rng rng(seed);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(90, 120, 150));
  for (int i = 0; i < 25; ++i) {
    const cv::Point p(rng.UniformInt(0, w), rng.UniformInt(0, h));
    cv::circle(img, p, rng.UniformInt(min_radius, max_radius),
               cv::Scalar(rng.UniformInt(0, 255), rng.UniformInt(0, 255), rng.UniformInt(0, 255)), cv::FILLED);
  }
  return img;
}

}  // namespace janus::testing_util
