// Learned model files (matcher/learned_model.h): a model YAML and its .pt weights. The
// first byte selects what the rest of the input is:
//   0: the model YAML, beside the tiny model's valid weights (fuzz/tiny_model.h): the
//      description, its checks, the weights name and size:hash check, and, when the hash
//      still matches, building the network it describes and loading the weights into it;
//   1: the .pt weights, beside the tiny model's YAML with `weights_id` set to the input's
//      own size:hash, so the hash check passes and libtorch's archive reader, the
//      per-parameter shape check and the load run on the fuzzed bytes (the post-hash path
//      of a real Load, no bypass);
//   2: the .pt weights beside the tiny model's YAML as saved: what a truncated or
//      corrupted weights file meets (the size:hash check).
// A model that loads is run once on a 32 x 32 image (when its input is at most 320 x 240,
// so a description asking for a 4096 x 4096 input, which is legitimate, does not make
// every execution take a second).
#include <opencv2/core.hpp>

#include "core/io.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/tiny_model.h"

namespace fs = std::filesystem;

namespace {

// The tiny model saved once per process: its YAML text and weights bytes.
struct Tiny {
  std::string yaml, weights;
  Tiny() {
    const fs::path dir = janus::fuzz::ScratchDir() / "tiny";
    fs::create_directories(dir);
    janus::LearnedModel::Create(janus::fuzz::TinyModelInfo(), 1)->Save(dir / "m.yaml");
    yaml = janus::ReadFile(dir / "m.yaml");
    weights = janus::ReadFile(dir / "m.pt");
  }
};

const Tiny& TinyModel() {
  static const Tiny tiny;
  return tiny;
}

// `yaml` with the value of its `weights_id:` line replaced by `id`.
std::string WithWeightsId(std::string yaml, const std::string& id) {
  const size_t k = yaml.find("weights_id: ");
  const size_t end = yaml.find('\n', k);
  return yaml.replace(k + 12, end - k - 12, id);
}

}  // namespace

JANUS_FUZZ_TARGET {
  if (input.empty()) return;
  const Tiny& tiny = TinyModel();
  const int which = static_cast<unsigned char>(input[0]) % 3;
  const std::string body = input.substr(1);
  using janus::fuzz::WriteScratch;
  std::string yaml = tiny.yaml, weights = tiny.weights;
  if (which == 0) yaml = body;
  if (which >= 1) weights = body;
  if (which == 1) yaml = WithWeightsId(yaml, janus::LearnedWeightsId(body));
  WriteScratch("m/m.pt", weights);
  const auto model = janus::LearnedModel::Load(WriteScratch("m/m.yaml", yaml));
  if (model->info().input_width * model->info().input_height > 320 * 240) return;
  const cv::Mat image(32, 32, CV_8UC3, cv::Scalar(10, 100, 200));
  const janus::DenseTensor t = model->Extract(image);
  model->Global(t.View());
}
