#include "matcher/torch_model_file.h"

#include <chrono>
#include <ctime>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/io.h"
#include "core/rng.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

std::string ShapeText(at::IntArrayRef sizes) {
  std::ostringstream s;
  for (size_t i = 0; i < sizes.size(); ++i) s << (i ? "x" : "") << sizes[i];
  return s.str();
}

}  // namespace

std::string WeightsId(const std::string& bytes) {
  std::ostringstream s;
  s << bytes.size() << ":" << std::hex << HashString(bytes);
  return s.str();
}

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string FirstMismatch(const torch::nn::Module& module, torch::serialize::InputArchive& archive,
                          const std::string& prefix) {
  for (const auto& p : module.named_parameters(/*recurse=*/false)) {
    torch::Tensor stored;
    if (!archive.try_read(p.key(), stored)) return prefix + p.key() + ": missing";
    if (stored.sizes() != p.value().sizes())
      return prefix + p.key() + ": stored " + ShapeText(stored.sizes()) + ", expected " +
             ShapeText(p.value().sizes());
  }
  for (const auto& b : module.named_buffers(/*recurse=*/false)) {
    torch::Tensor stored;
    if (!archive.try_read(b.key(), stored, /*is_buffer=*/true)) return prefix + b.key() + ": missing";
    if (stored.sizes() != b.value().sizes())
      return prefix + b.key() + ": stored " + ShapeText(stored.sizes()) + ", expected " +
             ShapeText(b.value().sizes());
  }
  for (const auto& c : module.named_children()) {
    torch::serialize::InputArchive sub;
    if (!archive.try_read(c.key(), sub)) return prefix + c.key() + ": missing";
    const std::string m = FirstMismatch(*c.value(), sub, prefix + c.key() + ".");
    if (!m.empty()) return m;
  }
  return "";
}

int CopyMatching(torch::nn::Module& module, torch::serialize::InputArchive& archive) {
  torch::NoGradGuard guard;
  int n = 0;
  for (auto& p : module.named_parameters(/*recurse=*/false)) {
    torch::Tensor stored;
    if (archive.try_read(p.key(), stored) && stored.sizes() == p.value().sizes()) p.value().copy_(stored), ++n;
  }
  for (auto& b : module.named_buffers(/*recurse=*/false)) {
    torch::Tensor stored;
    if (archive.try_read(b.key(), stored, true) && stored.sizes() == b.value().sizes()) b.value().copy_(stored), ++n;
  }
  for (auto& c : module.named_children()) {
    torch::serialize::InputArchive sub;
    if (archive.try_read(c.key(), sub)) n += CopyMatching(*c.value(), sub);
  }
  return n;
}

std::string SaveModuleWeights(const torch::nn::Module& module, const fs::path& weights) {
  std::string bytes;
  {
    std::ostringstream s;
    torch::serialize::OutputArchive archive;
    module.save(archive);
    archive.save_to(s);
    bytes = s.str();
  }
  WriteFileAtomic(weights, bytes);
  return WeightsId(bytes);
}

fs::path WeightsBeside(const fs::path& yaml_path, const std::string& weights_name) {
  if (weights_name.empty() || fs::path(weights_name).filename().string() != weights_name) return {};
  return yaml_path.parent_path() / weights_name;
}

void LoadModuleWeights(torch::nn::Module& module, const fs::path& weights, const fs::path& yaml_path,
                       const std::string& weights_id) {
  if (!fs::is_regular_file(weights))
    JANUS_INPUT_ERROR(weights.string() << ": weights file named by " << yaml_path.string()
                                       << " is missing or not a regular file");
  const std::string bytes = ReadFile(weights);
  const std::string id = WeightsId(bytes);
  if (id != weights_id)
    JANUS_INPUT_ERROR(weights.string() << ": size:hash is " << id << " but " << yaml_path.string()
                                       << " key 'weights_id' says " << weights_id
                                       << " (truncated, corrupted or from another model)");
  try {
    torch::serialize::InputArchive archive;
    std::istringstream s(bytes);
    archive.load_from(s);
    const std::string mismatch = FirstMismatch(module, archive, "");
    if (!mismatch.empty())
      JANUS_INPUT_ERROR(weights.string() << ": weights do not fit the architecture described by "
                                         << yaml_path.string() << ": parameter " << mismatch);
    module.load(archive);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    JANUS_INPUT_ERROR(weights.string() << ": weights do not fit the architecture described by "
                                       << yaml_path.string() << ": " << what);
  } catch (const std::exception& e) {
    // libtorch's archive reader throws more than c10::Error: a corrupt code/ entry of the
    // archive gives torch::jit::ErrorReport (found by fuzz/model; it ended the process).
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    JANUS_INPUT_ERROR(weights.string() << ": not a readable weights archive: " << what);
  }
}

torch::Tensor ImagesToNormalisedRgb(const std::vector<cv::Mat>& images, int W, int H,
                                    const std::vector<double>& mean, const std::vector<double>& std,
                                    const std::string& who) {
  torch::Tensor out = torch::empty({static_cast<long>(images.size()), 3, H, W});
  float* dst = out.data_ptr<float>();
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Mat img = images[i];
    if (img.empty()) JANUS_INPUT_ERROR(who << ": empty image");
    if (img.type() == CV_8UC1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    if (img.type() != CV_8UC3) JANUS_INPUT_ERROR(who << ": image must be 8-bit grey or BGR");
    if (img.cols != W || img.rows != H) cv::resize(img, img, cv::Size(W, H), 0, 0, cv::INTER_AREA);
    float* plane[3] = {dst + (i * 3 + 0) * H * W, dst + (i * 3 + 1) * H * W, dst + (i * 3 + 2) * H * W};
    const float scale[3] = {static_cast<float>(1.0 / (255.0 * std[0])),
                            static_cast<float>(1.0 / (255.0 * std[1])),
                            static_cast<float>(1.0 / (255.0 * std[2]))};
    const float offset[3] = {static_cast<float>(mean[0] / std[0]),
                             static_cast<float>(mean[1] / std[1]),
                             static_cast<float>(mean[2] / std[2])};
    for (int y = 0; y < H; ++y) {
      const uint8_t* row = img.ptr<uint8_t>(y);
      for (int x = 0; x < W; ++x)
        for (int c = 0; c < 3; ++c)  // BGR in, RGB planes out.
          plane[c][y * W + x] = row[3 * x + (2 - c)] * scale[c] - offset[c];
    }
  }
  return out;
}

void EmitModelFileHead(YAML::Emitter& e, const char* format, int format_version,
                       const std::string& architecture, const fs::path& weights,
                       const std::string& weights_id) {
  e << YAML::Key << "format" << YAML::Value << format;
  e << YAML::Key << "format_version" << YAML::Value << format_version;
  e << YAML::Key << "architecture" << YAML::Value << architecture;
  e << YAML::Key << "weights" << YAML::Value << weights.filename().string();
  e << YAML::Key << "weights_id" << YAML::Value << weights_id;
}

void ReadModelFileHead(YamlMap& map, const char* format, int format_version, std::string* architecture,
                       std::string* weights_name, std::string* weights_id) {
  std::string f;
  int version = 0;
  map.Require("format", &f);
  if (f != format) map.Fail("format", "expected '" + std::string(format) + "', got '" + f + "'");
  map.Require("format_version", &version);
  if (version != format_version)
    map.Fail("format_version", "this janus reads version " + std::to_string(format_version) + ", got " +
                                   std::to_string(version));
  map.Require("architecture", architecture);
  map.Require("weights", weights_name);
  map.Require("weights_id", weights_id);
}

fs::path RequireWeightsBeside(YamlMap& map, const fs::path& yaml_path, const std::string& weights_name) {
  const fs::path weights = WeightsBeside(yaml_path, weights_name);
  if (weights.empty())
    map.Fail("weights", "must be a file name beside the YAML (no folders), got '" + weights_name + "'");
  return weights;
}

}  // namespace janus
