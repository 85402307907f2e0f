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
//      finiteness checks run on the fuzzed bytes;
//   4: the cell VLAD centres (c.vlad.bin) beside the tiny colour model's YAML with
//      `cell_vlad_id` set to the input's own size:hash: their size and unit-length checks,
//      then the global descriptor of an image with them;
//   5: the cell VLAD projection (c.vladproj.bin) beside the tiny colour model's YAML with a
//      VLAD context and `cell_vlad_projection_id` set to the input's own size:hash: its size,
//      finiteness and unit-axis checks, then the dense tensor of a bright and a dark image.
// A valid whitening file, valid centres and a valid projection lie beside every YAML, so a
// fuzzed YAML that names them (the whitened, colour and VLAD-context seeds) reaches their
// checks too.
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
  std::string yaml, weights, whitened_yaml, whitening, colour_yaml, colour_weights, vlad, context_yaml, projection;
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
    auto colour = janus::LearnedModel::Create(janus::fuzz::TinyColourModelInfo(), 1);
    janus::fuzz::AddTinyCellVlad(*colour);
    colour->Save(dir / "c" / "c.yaml");
    colour_yaml = janus::ReadFile(dir / "c" / "c.yaml");
    colour_weights = janus::ReadFile(dir / "c" / "c.pt");
    vlad = janus::ReadFile(dir / "c" / "c.vlad.bin");
    janus::fuzz::AddTinyVladProjection(*colour);
    colour->Save(dir / "p" / "c.yaml");
    context_yaml = janus::ReadFile(dir / "p" / "c.yaml");
    projection = janus::ReadFile(dir / "p" / "c.vladproj.bin");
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
  const int which = static_cast<unsigned char>(input[0]) % 6;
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
  std::string vlad = tiny.vlad;
  if (which == 4) vlad = body;
  const std::string projection = which == 5 ? body : tiny.projection;
  WriteScratch("m/m.pt", weights);
  WriteScratch("m/m.whitening.bin", whitening);
  WriteScratch("m/c.pt", tiny.colour_weights);
  WriteScratch("m/c.vlad.bin", vlad);
  WriteScratch("m/c.vladproj.bin", projection);
  if (which == 4) {
    const auto colour = janus::LearnedModel::Load(
        WriteScratch("m/c.yaml", WithId(tiny.colour_yaml, "cell_vlad_id", janus::LearnedWeightsId(body))));
    colour->GlobalOfImage(cv::Mat(32, 32, CV_8UC3, cv::Scalar(10, 100, 200)));
    colour->GlobalOfImage(cv::Mat(32, 32, CV_8UC3, cv::Scalar(5, 5, 5)));  // Dark.
    return;
  }
  if (which == 5) {
    const auto context = janus::LearnedModel::Load(WriteScratch(
        "m/c.yaml", WithId(tiny.context_yaml, "cell_vlad_projection_id", janus::LearnedWeightsId(body))));
    context->Extract(cv::Mat(32, 32, CV_8UC3, cv::Scalar(10, 100, 200)));
    context->Extract(cv::Mat(32, 32, CV_8UC3, cv::Scalar(5, 5, 5)));  // Dark.
    return;
  }
  const auto model = janus::LearnedModel::Load(WriteScratch("m/m.yaml", yaml));
  if (model->info().input_width * model->info().input_height > 320 * 240) return;
  const cv::Mat image(32, 32, CV_8UC3, cv::Scalar(10, 100, 200));
  const janus::DenseTensor t = model->Extract(image);
  if (model->GlobalFromImage()) {  // A fuzzed YAML may name another head (the colour seed does).
    model->GlobalOfImage(image);
    return;
  }
  const std::vector<float> g = model->Global(t.View());
  model->RetrievalDescriptor(g, false);
  model->RetrievalDescriptor(g, true);
}
