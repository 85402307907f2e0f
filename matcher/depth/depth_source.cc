#include "matcher/depth/depth_source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/npz.h"
#include "core/options.h"
#include "analysis/depth_quality/depth_quality.h"
#include "matcher/depth/depth_model.h"

namespace janus {
namespace fs = std::filesystem;

namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

const std::vector<std::string>& ExternalFormats() {
  static const std::vector<std::string> kFormats = {"exr", "png16", "npz"};
  return kFormats;
}

std::string FormatExtension(const std::string& format) {
  if (format == "png16") return ".png";
  return "." + format;
}

// Frame count and image size of a camera, for Validate().
int NumFrames(const Dataset& dataset, const std::string& traverse) {
  return dataset.ReadTraverse(traverse).num_frames;
}

void CheckCameraExists(const Dataset& dataset, const std::string& traverse,
                       const std::string& camera) {
  const fs::path dir = dataset.root() / traverse / camera;
  if (!fs::is_directory(dir))
    JANUS_INPUT_ERROR(dir.string() << ": no camera '" << camera << "' in traverse '" << traverse
                                   << "'");
}

class GtDepthSource : public DepthSource {
 public:
  std::string Name() const override { return "gt"; }
  void Validate(const Dataset& dataset, const std::string& traverse,
                const std::string& camera) const override {
    CheckCameraExists(dataset, traverse, camera);
    if (!dataset.HasDepth(traverse, camera))
      JANUS_INPUT_ERROR((dataset.root() / traverse / camera / "depth").string()
                        << ": the dataset has no ground-truth depth for this camera");
  }
  cv::Mat Depth(const Dataset& dataset, const std::string& traverse, const std::string& camera,
                int frame) const override {
    return dataset.ReadDepth(traverse, camera, frame);
  }
};

class NoisyDepthSource : public GtDepthSource {
 public:
  explicit NoisyDepthSource(DepthNoiseOptions options) : options_(std::move(options)) {}
  std::string Name() const override { return "noisy"; }
  cv::Mat Depth(const Dataset& dataset, const std::string& traverse, const std::string& camera,
                int frame) const override {
    const cv::Mat gt = GtDepthSource::Depth(dataset, traverse, camera, frame);
    DepthNoiseFrame f;
    f.focal_px = dataset.ReadCalib(traverse, camera).camera.fx();
    f.baseline_m = options_.baseline_m;
    return ApplyDepthNoise(options_, f, traverse, camera, frame, gt);
  }

 private:
  DepthNoiseOptions options_;
};

class StereoDepthSource : public DepthSource {
 public:
  explicit StereoDepthSource(StereoDepthOptions options) : options_(std::move(options)) {}
  std::string Name() const override { return "stereo"; }
  void Validate(const Dataset& dataset, const std::string& traverse,
                const std::string& camera) const override {
    CheckCameraExists(dataset, traverse, camera);
    ResolveStereoRig(dataset, traverse, camera, options_);
  }
  cv::Mat Depth(const Dataset& dataset, const std::string& traverse, const std::string& camera,
                int frame) const override {
    const StereoRig rig = ResolveStereoRig(dataset, traverse, camera, options_);
    return StereoDepth(dataset.ReadRgb(traverse, rig.left_camera, frame),
                       dataset.ReadRgb(traverse, rig.right_camera, frame), rig, options_);
  }

 private:
  StereoDepthOptions options_;
};

class ExternalDepthSource : public DepthSource {
 public:
  explicit ExternalDepthSource(ExternalDepthOptions options) : options_(std::move(options)) {}
  std::string Name() const override { return "external"; }
  void Validate(const Dataset& dataset, const std::string& traverse,
                const std::string& camera) const override {
    CheckCameraExists(dataset, traverse, camera);
    const fs::path dir = fs::path(options_.root) / traverse / camera;
    if (!fs::is_directory(dir))
      JANUS_INPUT_ERROR(dir.string() << ": external depth folder is missing (expected "
                                     << options_.FramePath(traverse, camera, 0) << ", ...)");
    const int n = NumFrames(dataset, traverse);
    int missing = 0;
    std::string first;
    for (int f = 0; f < n; ++f) {
      const std::string p = options_.FramePath(traverse, camera, f);
      if (!fs::exists(p)) {
        if (missing == 0) first = p;
        ++missing;
      }
    }
    if (missing > 0)
      JANUS_INPUT_ERROR(first << ": missing external depth frame (" << missing << " of " << n
                              << " frames of " << traverse << "/" << camera << " missing)");
  }
  cv::Mat Depth(const Dataset& dataset, const std::string& traverse, const std::string& camera,
                int frame) const override {
    const std::string path = options_.FramePath(traverse, camera, frame);
    if (!fs::exists(path)) JANUS_INPUT_ERROR(path << ": missing external depth frame");
    cv::Mat depth = ReadDepthFile(path, options_);
    const Camera cam = dataset.ReadCalib(traverse, camera).camera;
    if (depth.cols != cam.width || depth.rows != cam.height) {
      if (!options_.resize)
        JANUS_INPUT_ERROR(path << ": depth map is " << depth.cols << "x" << depth.rows
                               << " but camera '" << camera << "' is " << cam.width << "x"
                               << cam.height << " (set external.resize: true to resize)");
      cv::Mat resized;
      cv::resize(depth, resized, {cam.width, cam.height}, 0, 0, cv::INTER_NEAREST);
      depth = resized;
    }
    return depth;
  }

 private:
  ExternalDepthOptions options_;
};

const std::vector<std::string>& AlignModes() {
  static const std::vector<std::string> kModes = {"none", "median", "robust"};
  return kModes;
}

double MedianOf(std::vector<float> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

// A monocular network on each frame (matcher/depth/depth_model.h). The model is loaded once;
// every call runs libtorch on one intra-op thread, so callers parallelise over frames and
// the depth does not depend on their thread count.
class LearnedDepthSource : public DepthSource {
 public:
  explicit LearnedDepthSource(LearnedDepthOptions options) : options_(std::move(options)) {
    UseOneTorchThreadPerCall();
    model_ = DepthModel::Load(options_.ResolvedModel());
  }
  std::string Name() const override { return "learned"; }
  void Validate(const Dataset& dataset, const std::string& traverse,
                const std::string& camera) const override {
    CheckCameraExists(dataset, traverse, camera);
    if (!fs::is_directory(dataset.root() / traverse / camera / "rgb"))
      JANUS_INPUT_ERROR((dataset.root() / traverse / camera / "rgb").string()
                        << ": learned depth needs the camera's images");
    if (options_.align != "none" && !dataset.HasDepth(traverse, camera))
      JANUS_INPUT_ERROR((dataset.root() / traverse / camera / "depth").string()
                        << ": learned depth with align '" << options_.align
                        << "' needs ground-truth depth for this camera");
  }
  cv::Mat Depth(const Dataset& dataset, const std::string& traverse, const std::string& camera,
                int frame) const override {
    cv::Mat depth = model_->Predict(dataset.ReadRgb(traverse, camera, frame));
    if (options_.align == "none") return depth;
    cv::Mat gt = dataset.ReadDepth(traverse, camera, frame).clone();
    if (gt.size() != depth.size()) return depth;  // evaluate-depth reports the size mismatch.
    gt.setTo(0, gt > options_.align_max_depth_m);
    if (options_.align == "median") {
      std::vector<float> p, g;
      for (int r = 0; r < gt.rows; ++r)
        for (int c = 0; c < gt.cols; ++c)
          if (gt.at<float>(r, c) > 0) {
            p.push_back(depth.at<float>(r, c));
            g.push_back(gt.at<float>(r, c));
          }
      if (!p.empty()) depth *= MedianOf(g) / MedianOf(p);
      return depth;
    }
    const DepthAlignment a = AlignDepth(depth, gt, DepthAlignmentOptions());
    cv::Mat aligned = depth * a.scale + a.shift;
    aligned.setTo(0, aligned < 0);  // Pushed below zero by the shift: no depth.
    return aligned;
  }

 private:
  LearnedDepthOptions options_;
  std::unique_ptr<DepthModel> model_;
};

}  // namespace

void LearnedDepthOptions::Check() const {
  JANUS_CHECK_OPTION(LearnedDepthOptions, model, !model.empty());
  if (std::find(AlignModes().begin(), AlignModes().end(), align) == AlignModes().end())
    JANUS_INPUT_ERROR("LearnedDepthOptions::align = '" << align << "': unknown alignment; valid: "
                                                       << JoinNames(AlignModes()));
  JANUS_CHECK_OPTION(LearnedDepthOptions, align_max_depth_m,
                     std::isfinite(align_max_depth_m) && align_max_depth_m > 0);
}

std::string LearnedDepthOptions::ResolvedModel() const {
  const fs::path p(model);
  if (p.is_absolute() || fs::exists(p)) return model;
  const fs::path shipped = fs::path(JANUS_SOURCE_DIR) / p;
  return fs::exists(shipped) ? shipped.string() : model;
}

void ExternalDepthOptions::Check() const {
  JANUS_CHECK_OPTION(ExternalDepthOptions, root, !root.empty());
  bool known = false;
  for (const auto& f : ExternalFormats()) known |= (f == format);
  if (!known)
    JANUS_INPUT_ERROR("ExternalDepthOptions::format = '" << format
                                                         << "': unknown format; valid: "
                                                         << JoinNames(ExternalFormats()));
  JANUS_CHECK_OPTION(ExternalDepthOptions, png_scale_m,
                     std::isfinite(png_scale_m) && png_scale_m > 0);
  JANUS_CHECK_OPTION(ExternalDepthOptions, npz_key, !npz_key.empty());
}

std::string ExternalDepthOptions::FramePath(const std::string& traverse,
                                            const std::string& camera, int frame) const {
  return (fs::path(root) / traverse / camera / (FrameName(frame) + FormatExtension(format)))
      .string();
}

const std::vector<std::string>& DepthSourceTypes() {
  static const std::vector<std::string> kTypes = {"gt", "noisy", "stereo", "external", "learned"};
  return kTypes;
}

void DepthSourceOptions::Check() const {
  bool known = false;
  for (const auto& t : DepthSourceTypes()) known |= (t == type);
  if (!known) {
    const std::string hint = DidYouMean(type, DepthSourceTypes());
    JANUS_INPUT_ERROR("DepthSourceOptions::type = '"
                      << type << "': unknown depth source"
                      << (hint.empty() ? "" : " (did you mean '" + hint + "'?)")
                      << "; valid: " << JoinNames(DepthSourceTypes()));
  }
  if (type == "noisy") noisy.Check();
  if (type == "stereo") stereo.Check();
  if (type == "external") external.Check();
  if (type == "learned") learned.Check();
}

std::string DepthSourceOptions::Describe() const {
  std::ostringstream s;
  s.precision(17);
  s << "type=" << type;
  if (type == "noisy") {
    s << " seed=" << noisy.seed << " baseline_m=" << noisy.baseline_m << " models=[";
    const auto models = noisy.ResolvedModels();
    for (size_t i = 0; i < models.size(); ++i)
      s << (i ? "," : "") << models[i].type << ":" << models[i].severity;
    s << "]";
  } else if (type == "stereo") {
    StereoDepthOptions::ForEachYamlField(stereo, [&s](const char* key, const auto& field) {
      s << " " << key << "=" << field;
    });
  } else if (type == "external") {
    s << " root=" << external.root << " format=" << external.format;
    if (external.format == "png16") s << " png_scale_m=" << external.png_scale_m;
    if (external.format == "npz") s << " npz_key=" << external.npz_key;
    s << " resize=" << (external.resize ? "true" : "false");
  } else if (type == "learned") {
    // The weights' size:hash, so a retrained model under the same path is never reused.
    s << " model=" << learned.model << " weights=" << DepthModelWeightsId(learned.ResolvedModel())
      << " align=" << learned.align;
    if (learned.align != "none") s << " align_max_depth_m=" << learned.align_max_depth_m;
  }
  return s.str();
}

std::unique_ptr<DepthSource> DepthSource::Create(const DepthSourceOptions& options) {
  options.Check();
  if (options.type == "gt") return std::make_unique<GtDepthSource>();
  if (options.type == "noisy") return std::make_unique<NoisyDepthSource>(options.noisy);
  if (options.type == "stereo") return std::make_unique<StereoDepthSource>(options.stereo);
  if (options.type == "learned") return std::make_unique<LearnedDepthSource>(options.learned);
  return std::make_unique<ExternalDepthSource>(options.external);
}

cv::Mat ReadDepthFile(const std::string& path, const ExternalDepthOptions& options) {
  const std::string ext = fs::path(path).extension().string();
  cv::Mat depth;
  if (ext == ".exr") {
    depth = ReadDepthExr(path);
  } else if (ext == ".png") {
    const cv::Mat raw = ReadImage(path, cv::IMREAD_UNCHANGED);
    if (raw.type() != CV_16UC1)
      JANUS_INPUT_ERROR(path << ": depth PNG must be single-channel 16-bit (got "
                             << raw.channels() << " channel(s) of "
                             << (raw.depth() == CV_8U ? "8" : "other") << "-bit)");
    raw.convertTo(depth, CV_32FC1, options.png_scale_m);
  } else if (ext == ".npz") {
    const NpyArray a = ReadNpzArray(path, options.npz_key);
    // H x W, or 1 x H x W / H x W x 1 as estimators often save them.
    std::vector<int64_t> shape;
    for (int64_t d : a.shape)
      if (d != 1) shape.push_back(d);
    if (a.shape.size() < 2 || a.shape.size() > 3 || shape.size() != 2)
      JANUS_INPUT_ERROR(path << ": array '" << options.npz_key
                             << "' must be H x W (or 1 x H x W, H x W x 1) depth in metres");
    if (a.dtype != "f4" && a.dtype != "f8")
      JANUS_INPUT_ERROR(path << ": array '" << options.npz_key << "' has dtype " << a.dtype
                             << ", expected float32 or float64 metres");
    const std::vector<float> v = a.ToFloat();
    depth = cv::Mat(static_cast<int>(shape[0]), static_cast<int>(shape[1]), CV_32FC1);
    std::copy(v.begin(), v.end(), depth.ptr<float>(0));
  } else {
    JANUS_INPUT_ERROR(path << ": unknown depth file type '" << ext
                           << "' (expected .exr, .png or .npz)");
  }
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c)
      if (!std::isfinite(row[c]) || row[c] < 0)
        JANUS_INPUT_ERROR(path << ": depth at pixel (" << c << ", " << r << ") is " << row[c]
                               << ". Violated constraint: finite and >= 0");
  }
  return depth;
}

void EmitDepthSourceOptions(YAML::Emitter& e, const DepthSourceOptions& o) {
  e << YAML::Key << "type" << YAML::Value << o.type;
  auto map = [&e](const char* key, const auto& options) {
    e << YAML::Key << key << YAML::Value << YAML::BeginMap;
    EmitYamlFields(e, options);
    e << YAML::EndMap;
  };
  if (o.type == "noisy") {
    e << YAML::Key << "noisy" << YAML::Value;
    EmitDepthNoiseOptions(e, o.noisy);
  } else if (o.type == "stereo") {
    map("stereo", o.stereo);
  } else if (o.type == "external") {
    map("external", o.external);
  } else if (o.type == "learned") {
    map("learned", o.learned);
  }
}

void ReadDepthSourceOptions(YamlMap* map, DepthSourceOptions* options) {
  map->Get("type", &options->type);
  {
    YamlMap m = map->Child("noisy");
    ReadDepthNoiseOptions(&m, &options->noisy);
    m.Finish();
  }
  {
    YamlMap m = map->Child("stereo");
    StereoDepthOptions& o = options->stereo;
    GetYamlFields(&m, &o);
    m.Finish();
    CheckAt(m, [&] { o.Check(); });
  }
  {
    YamlMap m = map->Child("external");
    ExternalDepthOptions& o = options->external;
    GetYamlFields(&m, &o);
    m.Finish();
    if (options->type == "external") {
      try {
        o.Check();
      } catch (const OptionViolation& v) {
        m.Fail(v.field(), v.what());
      } catch (const InputError& e) {  // An unknown format.
        m.Fail("format", e.what());
      }
    }
  }
  {
    YamlMap m = map->Child("learned");
    LearnedDepthOptions& o = options->learned;
    GetYamlFields(&m, &o);
    m.Finish();
    if (options->type == "learned") {
      try {
        o.Check();
      } catch (const OptionViolation& v) {
        m.Fail(v.field(), v.what());
      } catch (const InputError& e) {  // An unknown alignment.
        m.Fail("align", e.what());
      }
    }
  }
  try {
    options->Check();
  } catch (const OptionViolation&) {
    throw;
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind("DepthSourceOptions::type", 0) == 0) map->Fail("type", e.what());
    throw;
  }
}

}  // namespace janus
