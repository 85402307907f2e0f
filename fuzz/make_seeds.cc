// Writes the binary seed corpora (fuzz/corpus/{npz,npy,image}) with janus's own writers:
//   build/fuzz/fuzz_make_seeds fuzz/corpus
// The text corpora are plain files written by hand. Rerun when the writers change.
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "core/io.h"
#include "core/npz.h"
#include "fuzz/tiny_model.h"

namespace fs = std::filesystem;
using namespace janus;

namespace {
void Put(const fs::path& p, const std::string& prefix, const fs::path& from) {
  std::string body = ReadFile(from);
  std::ofstream(p, std::ios::binary) << prefix << body;
}
}  // namespace

int main(int argc, char** argv) {
  const fs::path root = argc > 1 ? argv[1] : "fuzz/corpus";
  for (const char* d : {"npz", "npy", "image", "model"}) fs::create_directories(root / d);
  const float f[6] = {1, 2, 3, 4, 5, 6.5f};
  const int32_t i[3] = {-1, 0, 7};
  const NpyArray a = NpyArray::FromFloat({2, 3}, f), b = NpyArray::FromInt32({3}, i);
  WriteNpz(root / "npz/stored.npz", {{"arr_0", a}, {"idx", b}}, false);
  WriteNpz(root / "npz/deflate.npz", {{"arr_0", a}}, true);
  WriteNpy(root / "npy/f4.npy", a);
  WriteNpy(root / "npy/i4.npy", b);
  const double d[2] = {0.5, -2};
  WriteNpy(root / "npy/f8.npy", NpyArray::FromDouble({1, 2}, d));
  const fs::path tmp = fs::temp_directory_path() / "janus_make_seeds";
  fs::create_directories(tmp);
  cv::Mat rgb(6, 8, CV_8UC3), gray(6, 8, CV_8UC1), depth(6, 8, CV_32FC1);
  cv::randu(rgb, 0, 255);
  cv::randu(gray, 0, 20);
  cv::randu(depth, 0, 100);
  WriteImage(tmp / "rgb.png", rgb);
  WriteImage(tmp / "gray.png", gray);
  WriteDepthExr(tmp / "depth.exr", depth);
  // The first byte selects the reader (fuzz_image.cc): 0 colour, 1 unchanged, 2 EXR.
  Put(root / "image/rgb.png.seed", std::string(1, '\0'), tmp / "rgb.png");
  Put(root / "image/gray.png.seed", std::string(1, '\1'), tmp / "gray.png");
  Put(root / "image/depth.exr.seed", std::string(1, '\2'), tmp / "depth.exr");
  // The first byte selects the file (fuzz_model.cc): 0 the model YAML, 1 the weights
  // (hash matched), 2 the weights (hash as saved), 3 the whitening, 4 the cell VLAD, 5 the
  // cell VLAD projection.
  janus::LearnedModel::Create(janus::fuzz::TinyModelInfo(), 1)->Save(tmp / "m.yaml");
  Put(root / "model/yaml.seed", std::string(1, '\0'), tmp / "m.yaml");
  Put(root / "model/weights.seed", std::string(1, '\1'), tmp / "m.pt");
  Put(root / "model/weights-as-saved.seed", std::string(1, '\2'), tmp / "m.pt");
  // 3 the whitening (hash matched); a whitened YAML as mode 0's seed.
  auto whitened = janus::LearnedModel::Create(janus::fuzz::TinyModelInfo(), 1);
  janus::fuzz::AddTinyWhitening(*whitened);
  whitened->SaveBesideWeights(tmp / "w" / "m.yaml");
  Put(root / "model/whitened-yaml.seed", std::string(1, '\0'), tmp / "w" / "m.yaml");
  Put(root / "model/whitening.seed", std::string(1, '\3'), tmp / "w" / "m.whitening.bin");
  // 4 the cell VLAD centres (hash matched); the colour model's YAML as mode 0's seed (its
  // c.pt and c.vlad.bin lie beside every fuzzed YAML).
  auto colour = janus::LearnedModel::Create(janus::fuzz::TinyColourModelInfo(), 1);
  janus::fuzz::AddTinyCellVlad(*colour);
  colour->Save(tmp / "c" / "c.yaml");
  Put(root / "model/cell-vlad.seed", std::string(1, '\4'), tmp / "c" / "c.vlad.bin");
  Put(root / "model/colour-yaml.seed", std::string(1, '\0'), tmp / "c" / "c.yaml");
  // 5 the projection (hash matched); the colour model with a VLAD context as mode 0's seed.
  auto context = janus::LearnedModel::Create(janus::fuzz::TinyColourModelInfo(), 1);
  janus::fuzz::AddTinyCellVlad(*context);
  janus::fuzz::AddTinyVladProjection(*context);
  context->Save(tmp / "p" / "c.yaml");
  Put(root / "model/vlad-projection.seed", std::string(1, '\5'), tmp / "p" / "c.vladproj.bin");
  Put(root / "model/vlad-context-yaml.seed", std::string(1, '\0'), tmp / "p" / "c.yaml");
  janus::fuzz::AddTinyGate(*colour);  // A gated colour YAML (the same weights and centres).
  colour->Save(tmp / "g" / "c.yaml");
  Put(root / "model/gated-yaml.seed", std::string(1, '\0'), tmp / "g" / "c.yaml");
  fs::remove_all(tmp);
  return 0;
}
