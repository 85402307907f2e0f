#include "sim/render/blender/blender_renderer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImathBox.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>

#include "core/dataset.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/logging.h"

extern char** environ;

namespace fs = std::filesystem;

namespace janus::sim {
namespace {

std::string JsonString(const std::string& s) { return JsonQuote(s); }

std::string JsonNumber(double v) {
  JANUS_CHECK_MSG(std::isfinite(v), "non-finite number in a Blender job");
  return ShortestDouble(v);  // Reads back exactly.
}

std::string JsonVec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << JsonNumber(v.x()) << "," << JsonNumber(v.y()) << "," << JsonNumber(v.z()) << "]";
  return s.str();
}

std::string JsonPose(const Pose& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  std::ostringstream s;
  s << "{\"q\":[" << JsonNumber(q.w()) << "," << JsonNumber(q.x()) << "," << JsonNumber(q.y()) << ","
    << JsonNumber(q.z()) << "],\"t\":" << JsonVec(p.translation) << "}";
  return s.str();
}

}  // namespace

std::string BlenderAppearanceJson(const Appearance& a) {
  // Every condition parameter by its traverse.yaml name (Condition::ToMap, sorted), a colour's
  // <stem>_r, _g and _b as one [r, g, b] entry named <stem>.
  const std::map<std::string, double> params = a.ToMap();
  auto ends_with = [](const std::string& name, const char* suffix) {
    return name.size() > 2 && name.compare(name.size() - 2, 2, suffix) == 0;
  };
  std::ostringstream s;
  const char* separator = "";
  s << "{";
  for (const auto& [name, value] : params) {
    if (ends_with(name, "_g") || ends_with(name, "_b")) continue;  // With the colour's _r.
    s << separator;
    separator = ",";
    if (!ends_with(name, "_r")) {
      s << JsonString(name) << ":" << JsonNumber(value);
      continue;
    }
    const std::string stem = name.substr(0, name.size() - 2);
    s << JsonString(stem) << ":" << JsonVec({value, params.at(stem + "_g"), params.at(stem + "_b")});
  }
  s << "}";
  return s.str();
}

namespace {

// A private temporary folder, removed with everything in it.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "janus-blender-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      JANUS_FAILURE("blender renderer: cannot create a temporary folder " << pattern << ": "
                                                                          << std::strerror(errno));
    path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The last `n` lines of a text file ("" if unreadable).
std::string TailOfFile(const fs::path& path, int n) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += "\n  " + l;
  return out;
}

// A running child process; killed (SIGKILL) and reaped if still running at destruction.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& stderr_path) {
    int fds[2];
    if (pipe(fds) != 0) JANUS_FAILURE("blender renderer: pipe: " << std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    if (rc != 0) {
      close(fds[0]);
      pid_ = -1;
      if (rc == ENOENT)
        JANUS_FAILURE("blender renderer: cannot run '" << argv[0] << "': not found. Install Debian's "
                      "blender package (scripts/setup installs it: apt-get install --no-install-recommends "
                      "blender) or point JANUS_BLENDER at a blender executable");
      JANUS_FAILURE("blender renderer: cannot run '" << argv[0] << "': " << std::strerror(rc));
    }
    out_ = fdopen(fds[0], "r");
  }
  ~Child() {
    if (out_) std::fclose(out_);
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // The next line of the child's stdout (without the newline); false at end of output.
  bool ReadLine(std::string* line) {
    line->clear();
    int c;
    while ((c = std::fgetc(out_)) != EOF) {
      if (c == '\n') return true;
      line->push_back(static_cast<char>(c));
    }
    return !line->empty();
  }
  // Waits for the exit; the exit code, or 128 + signal.
  int Wait() {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return 255;
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
};

const cv::Mat& Channel(const std::map<std::string, cv::Mat>& channels, const std::string& suffix,
                       const fs::path& path) {
  for (const auto& [name, mat] : channels)
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return mat;
  JANUS_INPUT_ERROR(path.string() << ": no channel '*" << suffix << "' (is it a Blender multilayer EXR "
                                  "with that pass?)");
}

double LinearToSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

}  // namespace

void BlenderOptions::Check() const {
  JANUS_CHECK_OPTION(BlenderOptions, max_bounces, max_bounces >= 0);
  JANUS_CHECK_OPTION(BlenderOptions, threads, threads >= 0);
  JANUS_CHECK_OPTION(BlenderOptions, seed, seed >= 0);
  JANUS_CHECK_OPTION(BlenderOptions, error_tail_lines, error_tail_lines >= 1);
}

std::string BlenderExecutable() {
  const char* e = std::getenv("JANUS_BLENDER");
  return e && *e ? e : "blender";
}

fs::path BlenderScriptPath() {
  const char* e = std::getenv("JANUS_BLENDER_SCRIPT");
  if (e && *e) return e;
  return fs::path(JANUS_SOURCE_DIR) / "sim" / "render" / "blender" / "render_scene.py";
}

std::map<std::string, cv::Mat> ReadExrChannels(const fs::path& path) {
  if (!fs::exists(path)) JANUS_INPUT_ERROR(path.string() << ": no such EXR file");
  std::map<std::string, cv::Mat> out;
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    Imf::FrameBuffer fb;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
      cv::Mat& m = out[it.name()];
      m.create(h, w, CV_32FC1);
      char* base = ExrSliceBase(m.ptr<float>(0), dw.min.x, dw.min.y, w);
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const std::exception& e) {
    JANUS_INPUT_ERROR(path.string() << ": unreadable OpenEXR file: " << e.what());
  }
  return out;
}

RenderResult ConvertBlenderFrame(const fs::path& rgb_exr, const fs::path& data_exr, const Appearance& appearance,
                                 const Camera& camera, double far_clip_m, uint64_t noise_seed) {
  const auto rgb_ch = ReadExrChannels(rgb_exr);
  const auto data_ch = ReadExrChannels(data_exr);
  const cv::Mat& r = Channel(rgb_ch, ".Combined.R", rgb_exr);
  const cv::Mat& g = Channel(rgb_ch, ".Combined.G", rgb_exr);
  const cv::Mat& b = Channel(rgb_ch, ".Combined.B", rgb_exr);
  const cv::Mat& z = Channel(data_ch, ".Depth.Z", data_exr);
  const cv::Mat& index = Channel(data_ch, ".IndexOB.X", data_exr);
  const int w = camera.width, h = camera.height;
  if (r.cols != w || r.rows != h || z.cols != w || z.rows != h)
    JANUS_INPUT_ERROR(rgb_exr.string() << ": " << r.cols << "x" << r.rows << " (data " << z.cols << "x" << z.rows
                                       << "), expected " << w << "x" << h);
  RenderResult out;
  out.rgb.create(h, w, CV_8UC3);
  out.depth.create(h, w, CV_32FC1);
  out.labels.create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* rgb = out.rgb.ptr<cv::Vec3b>(y);
    float* depth = out.depth.ptr<float>(y);
    unsigned char* label = out.labels.ptr<unsigned char>(y);
    for (int x = 0; x < w; ++x) {
      const float c[3] = {b.at<float>(y, x), g.at<float>(y, x), r.at<float>(y, x)};
      for (int i = 0; i < 3; ++i)
        rgb[x][i] = static_cast<unsigned char>(std::lround(255.0 * LinearToSrgb(std::isfinite(c[i]) ? c[i] : 0.0)));
      const float d = z.at<float>(y, x);
      const long id = std::lround(index.at<float>(y, x));
      const bool hit = std::isfinite(d) && d > 0 && d <= far_clip_m && id >= 1 && id <= 256;
      depth[x] = hit ? d : 0.0f;
      label[x] = hit ? static_cast<unsigned char>(id - 1) : static_cast<unsigned char>(kSky);
    }
  }
  Appearance post = appearance;
  post.fog_density = 0;  // Blender renders the fog.
  PostProcess(post, camera.K, out.depth, noise_seed, &out.rgb);
  return out;
}

BlenderRenderer::BlenderRenderer(const RenderOptions& options, const BlenderOptions& blender)
    : options_(options), blender_(blender) {
  options_.Check();
  const int samples = options_.samples;
  JANUS_CHECK_OPTION(RenderOptions, samples, samples >= 1);
  blender_.Check();
}

BlenderRenderer::~BlenderRenderer() = default;

void BlenderRenderer::SetScene(const Scene& scene, const Appearance& condition, const GroupPresence& present) {
  scene_json_ = SceneToJson(scene);
  appearance_ = condition;
  present_ = present;
  has_scene_ = true;
}

RenderResult BlenderRenderer::Render(const Camera& camera, const Pose& world_from_camera, uint64_t noise_seed,
                                     const Pose* world_from_vehicle) {
  FrameRequest request;
  request.camera = camera;
  request.world_from_camera = world_from_camera;
  request.noise_seed = noise_seed;
  if (world_from_vehicle) request.world_from_vehicle = *world_from_vehicle;
  RenderResult out;
  RenderBatch({request}, [&](size_t, RenderResult&& r) { out = std::move(r); });
  return out;
}

void BlenderRenderer::RenderBatch(const std::vector<FrameRequest>& frames, const FrameSink& sink) {
  JANUS_CHECK_MSG(has_scene_, "BlenderRenderer::RenderBatch before SetScene");
  if (frames.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  const fs::path script = BlenderScriptPath();
  if (!fs::exists(script))
    JANUS_FAILURE("blender renderer: the script " << script.string() << " is missing (set JANUS_BLENDER_SCRIPT "
                  "to sim/render/blender/render_scene.py of the janus source tree)");
  TempFolder tmp;
  const fs::path scene_path = tmp.path() / "scene.json";
  WriteFileAtomic(scene_path, scene_json_);

  std::ostringstream job;
  job << "{\"scene_json\":" << JsonString(scene_path.string()) << ",\n";
  job << "\"appearance\":" << BlenderAppearanceJson(appearance_) << ",\n";
  job << "\"present_groups\":";
  if (present_) {
    job << "[";
    bool first = true;
    for (const std::string& g : *present_) {
      job << (first ? "" : ",") << JsonString(g);
      first = false;
    }
    job << "]";
  } else {
    job << "null";
  }
  job << ",\n\"options\":{\"samples\":" << options_.samples << ",\"segments\":" << options_.segments
      << ",\"near_clip_m\":" << JsonNumber(options_.near_clip_m)
      << ",\"far_clip_m\":" << JsonNumber(options_.far_clip_m) << ",\"max_bounces\":" << blender_.max_bounces
      << ",\"max_lamp_lights\":" << std::max(1, 2 * options_.max_lamp_lights) << ",\"threads\":" << blender_.threads
      << ",\"seed\":" << blender_.seed << "},\n\"frames\":[";
  std::vector<std::pair<fs::path, fs::path>> outputs;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRequest& f = frames[i];
    JANUS_CHECK(f.camera.width > 0 && f.camera.height > 0);
    const fs::path rgb = tmp.path() / ("frame_" + std::to_string(i) + "_rgb.exr");
    const fs::path data = tmp.path() / ("frame_" + std::to_string(i) + "_data.exr");
    outputs.push_back({rgb, data});
    job << (i ? ",\n" : "\n") << "{\"width\":" << f.camera.width << ",\"height\":" << f.camera.height
        << ",\"fx\":" << JsonNumber(f.camera.fx()) << ",\"fy\":" << JsonNumber(f.camera.fy())
        << ",\"cx\":" << JsonNumber(f.camera.cx()) << ",\"cy\":" << JsonNumber(f.camera.cy())
        << ",\"world_from_camera\":" << JsonPose(f.world_from_camera) << ",\"world_from_vehicle\":"
        << (f.world_from_vehicle ? JsonPose(*f.world_from_vehicle) : std::string("null"))
        << ",\"rgb_exr\":" << JsonString(rgb.string()) << ",\"data_exr\":" << JsonString(data.string()) << "}";
  }
  job << "]}\n";
  const fs::path job_path = tmp.path() / "job.json";
  WriteFileAtomic(job_path, job.str());

  const std::string exe = BlenderExecutable();
  const fs::path stderr_path = tmp.path() / "blender_stderr.txt";
  std::vector<std::string> argv = {exe, "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1",
                                   "--python", script.string(), "--", job_path.string()};
  JANUS_LOG_DEBUG("blender renderer: {} frames, {} samples: {} ... {}", frames.size(), options_.samples, exe,
                  job_path.string());
  Child child(argv, stderr_path);
  std::deque<std::string> stdout_tail;
  size_t done = 0;
  std::string line;
  const std::string tag = "JANUS_FRAME_DONE ";
  while (child.ReadLine(&line)) {
    if (line.rfind(tag, 0) == 0) {
      const size_t i = std::strtoul(line.c_str() + tag.size(), nullptr, 10);
      if (i != done || i >= frames.size())
        JANUS_FAILURE("blender renderer: unexpected progress line '" << line << "' after " << done << " of "
                                                                      << frames.size() << " frames");
      const FrameRequest& f = frames[i];
      RenderResult r = ConvertBlenderFrame(outputs[i].first, outputs[i].second, appearance_, f.camera,
                                           options_.far_clip_m, f.noise_seed);
      std::error_code ec;
      fs::remove(outputs[i].first, ec);
      fs::remove(outputs[i].second, ec);
      sink(i, std::move(r));
      ++done;
    } else {
      stdout_tail.push_back(line);
      if (static_cast<int>(stdout_tail.size()) > blender_.error_tail_lines) stdout_tail.pop_front();
    }
  }
  const int code = child.Wait();
  if (code != 0 || done != frames.size()) {
    std::string err = TailOfFile(stderr_path, blender_.error_tail_lines);
    if (err.empty())
      for (const auto& l : stdout_tail) err += "\n  " + l;
    JANUS_FAILURE("blender renderer: '" << exe << "' " << (code != 0 ? "exited with code " + std::to_string(code)
                                                                       : std::string("exited early"))
                                        << " after " << done << " of " << frames.size() << " frames; "
                                        << (err.empty() ? std::string("it printed nothing")
                                                        : "the end of its output:" + err));
  }
  last_batch_.frames = static_cast<int>(frames.size());
  last_batch_.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string BlenderUnavailableReason() {
  const std::string exe = BlenderExecutable();
  // The lookup posix_spawnp does: a name with a slash as is, else every PATH entry.
  if (exe.find('/') != std::string::npos) {
    if (access(exe.c_str(), X_OK) == 0) return "";
  } else {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "");
    for (std::string dir; std::getline(dirs, dir, ':');)
      if (access(((dir.empty() ? fs::path(".") : fs::path(dir)) / exe).c_str(), X_OK) == 0) return "";
  }
  return "blender executable '" + exe + "' not found (install blender or set JANUS_BLENDER)";
}

void RegisterBlenderRenderer() {
  RegisterRenderer({"blender",
                    [](const RenderOptions& options) -> std::unique_ptr<Renderer> {
                      return std::make_unique<BlenderRenderer>(options);
                    },
                    BlenderUnavailableReason});
}

}  // namespace janus::sim
