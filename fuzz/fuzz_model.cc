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
//      corrupted weights file meets (the size:hash check);
//   3: the whitening file (m.whitening.bin) beside the whitened tiny model's YAML with
//      `global_whitening_id` set to the input's own size:hash, so that its size and
//      finiteness checks run on the fuzzed bytes.
// A valid whitening file lies beside every YAML, so a fuzzed YAML that names it (the
// whitened seed) reaches its checks too.
// A model that loads is run once on a 32 x 32 image (when its input is at most 320 x 240,
// so a description asking for a 4096 x 4096 input, which is legitimate, does not make
// every execution take a second).
#include <opencv2/core.hpp>

#include "core/io.h"
#include "fuzz/fuzz_target.h"
#include "fuzz/tiny_model.h"

namespace fs = std::filesystem;

namespace {

// The tiny model saved once per process: its YAML text and weights bytes, and the whitened
// one's YAML and whitening bytes.
struct Tiny {
  std::string yaml, weights, whitened_yaml, whitening;
  Tiny() {
    const fs::path dir = janus::fuzz::ScratchDir() / "tiny";
    fs::create_directories(dir);
    auto model = janus::LearnedModel::Create(janus::fuzz::TinyModelInfo(), 1);
    model->Save(dir / "m.yaml");
    yaml = janus::ReadFile(dir / "m.yaml");
    weights = janus::ReadFile(dir / "m.pt");
    janus::fuzz::AddTinyWhitening(*model);
    model->SaveBesideWeights(dir / "w" / "m.yaml");
    whitened_yaml = janus::ReadFile(dir / "w" / "m.yaml");
    whitening = janus::ReadFile(dir / "w" / "m.whitening.bin");
  }
};

const Tiny& TinyModel() {
  static const Tiny tiny;
  return tiny;
}

// `yaml` with the value of its `<key>: ` line replaced by `id`.
std::string WithId(std::string yaml, const std::string& key, const std::string& id) {
  const std::string line = "\n" + key + ": ";
  const size_t k = yaml.find(line) + line.size();
  const size_t end = yaml.find('\n', k);
  return yaml.replace(k, end - k, id);
}

}  // namespace

JANUS_FUZZ_TARGET {
  if (input.empty()) return;
  const Tiny& tiny = TinyModel();
  const int which = static_cast<unsigned char>(input[0]) % 4;
  const std::string body = input.substr(1);
  using janus::fuzz::WriteScratch;
  std::string yaml = tiny.yaml, weights = tiny.weights, whitening = tiny.whitening;
  if (which == 0) yaml = body;
  if (which == 1 || which == 2) weights = body;
  if (which == 1) yaml = WithId(yaml, "weights_id", janus::LearnedWeightsId(body));
  if (which == 3) {
    whitening = body;
    yaml = WithId(tiny.whitened_yaml, "global_whitening_id", janus::LearnedWeightsId(body));
  }
  WriteScratch("m/m.pt", weights);
  WriteScratch("m/m.whitening.bin", whitening);
  const auto model = janus::LearnedModel::Load(WriteScratch("m/m.yaml", yaml));
  if (model->info().input_width * model->info().input_height > 320 * 240) return;
  const cv::Mat image(32, 32, CV_8UC3, cv::Scalar(10, 100, 200));
  const janus::DenseTensor t = model->Extract(image);
  if (model->GlobalFromImage()) return;  // The tiny model's head; a fuzzed YAML may name another.
  const std::vector<float> g = model->Global(t.View());
  model->RetrievalDescriptor(g, false);
  model->RetrievalDescriptor(g, true);
}
