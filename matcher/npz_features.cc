#include "matcher/npz_features.h"

#include <cstdio>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/npz.h"
#include "core/options.h"

namespace fs = std::filesystem;

namespace janus {

// The folder stays as given, as it always has.
void NpzFeatureOptions::Read(YamlMap& map, const fs::path&) {
  map.Get("folder", &folder);
  map.Get("stride", &stride);
}

void NpzFeatureOptions::Emit(YAML::Emitter& e) const {
  e << YAML::Key << "folder" << YAML::Value << folder;
  e << YAML::Key << "stride" << YAML::Value << stride;
}

void NpzFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(NpzFeatureOptions, folder, !folder.empty());
  JANUS_CHECK_OPTION(NpzFeatureOptions, stride, stride >= 1);
}

std::string NpzFeatureOptions::ConfigString() const {
  std::ostringstream s;
  s << "npz;folder=" << folder << ";stride=" << stride;
  return s.str();
}

void RegisterNpzFeatures() {
  RegisterFeatureExtractor<NpzFeatureOptions>();
}

std::string Seq2SingleTensorName(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%07d.npz", frame);
  return buf;
}

DenseTensor ReadSeq2SingleTensor(const fs::path& path, int stride) {
  const NpyArray a = ReadNpzArray(path, "arr_0");
  if (a.shape.size() != 3)
    JANUS_INPUT_ERROR(path.string() << ": arr_0 has " << a.shape.size()
                                    << " dimensions; expected rows x cols x C");
  DenseTensor t(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]),
                static_cast<int>(a.shape[2]), stride);
  t.data = a.ToFloat();
  for (float v : t.data)
    if (!std::isfinite(v)) JANUS_INPUT_ERROR(path.string() << ": arr_0 holds a non-finite value");
  return t;
}

void WriteSeq2SingleTensor(const fs::path& path, const TensorView& t) {
  WriteNpz(path, {{"arr_0", NpyArray::FromFloat({t.rows, t.cols, t.channels}, t.data)}}, true);
}

NpzFeatureExtractor::NpzFeatureExtractor(const NpzFeatureOptions& options) : options_(options) {
  options_.Check();
  const fs::path dir = options_.folder;
  if (!fs::is_directory(dir))
    JANUS_INPUT_ERROR("npz features: folder '" << dir.string() << "' does not exist");
  std::set<int> frames;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.path().extension() != ".npz") continue;
    const std::string stem = e.path().stem().string();
    char* end = nullptr;
    const long v = std::strtol(stem.c_str(), &end, 10);
    if (stem.empty() || *end != '\0' || v < 0)
      JANUS_INPUT_ERROR("npz features: '" << (dir / n).string()
                                          << "' is not named by a frame number (NNNNNNN.npz)");
    frames.insert(static_cast<int>(v));
  }
  if (frames.empty()) JANUS_INPUT_ERROR("npz features: no NNNNNNN.npz files in '" << dir.string() << "'");
  int expect = 0;
  for (int f : frames) {
    if (f != expect)
      JANUS_INPUT_ERROR("npz features: '" << (dir / Seq2SingleTensorName(expect)).string()
                                          << "' is missing (frames must be numbered 0.."
                                          << *frames.rbegin() << ")");
    ++expect;
  }
  num_frames_ = static_cast<int>(frames.size());
}

DenseTensor NpzFeatureExtractor::Extract(const cv::Mat&) const {
  JANUS_FAILURE("npz features are loaded by frame, not computed from images");
}

DenseTensor NpzFeatureExtractor::Load(int frame) const {
  if (frame < 0 || frame >= num_frames_)
    JANUS_INPUT_ERROR("npz features: frame " << frame << " not in '" << options_.folder << "' ("
                                             << num_frames_ << " frames)");
  return ReadSeq2SingleTensor(fs::path(options_.folder) / Seq2SingleTensorName(frame), options_.stride);
}

}  // namespace janus
