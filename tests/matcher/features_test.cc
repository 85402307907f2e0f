// Dense feature backends: builtin (shape, determinism, greyscale, discrimination), dnn (real
// models in ../shared/models, skipped when absent), npz (seq2single tensors), feature store.
#include <atomic>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "core/rng.h"
#include "matcher/builtin_features.h"
#include "matcher/dnn_features.h"
#include "matcher/feature_store.h"
#include "matcher/global_descriptor.h"
#include "matcher/keypoints.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "matcher/npz_features.h"
#include "matcher/retrieval.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::SharedDir;
using testing_util::TempDir;

// A random "street" of coloured rectangles and circles (seeded).
cv::Mat RandomScene(uint64_t seed, int w = 640, int h = 480) {
  Rng rng(seed);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(rng.UniformInt(0, 255), rng.UniformInt(0, 255), rng.UniformInt(0, 255)));
  for (int i = 0; i < 40; ++i) {
    const cv::Scalar col(rng.UniformInt(0, 255), rng.UniformInt(0, 255), rng.UniformInt(0, 255));
    const cv::Point p(rng.UniformInt(0, w), rng.UniformInt(0, h));
    if (rng.Bernoulli(0.5))
      cv::rectangle(img, p, p + cv::Point(rng.UniformInt(10, 150), rng.UniformInt(10, 150)), col, cv::FILLED);
    else
      cv::circle(img, p, rng.UniformInt(5, 60), col, cv::FILLED);
  }
  return img;
}

// Loading `yaml` is refused with an InputError naming `key`.
void ExpectLoadRefused(const std::filesystem::path& yaml, const std::string& key) {
  try {
    LearnedModel::Load(yaml);
    ADD_FAILURE() << yaml << " accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

// `info` fails its check with an InputError naming `key`.
void ExpectCheckRefused(const LearnedModelInfo& info, const std::string& key) {
  try {
    info.Check();
    ADD_FAILURE() << key << " accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(BuiltinFeatures, ShapeDeterminismAndGreyscale) {
  BuiltinFeatureOptions o;
  BuiltinFeatureExtractor ex(o);
  const cv::Mat img = RandomScene(1);
  const DenseTensor a = ex.Extract(img), b = ex.Extract(img);
  EXPECT_EQ(a.rows, 30);
  EXPECT_EQ(a.cols, 40);
  EXPECT_EQ(a.channels, 256);
  EXPECT_EQ(a.stride, 16);
  EXPECT_EQ(a.data, b.data);
  double sum = 0;
  for (float v : a.data) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.f);
    sum += v;
  }
  EXPECT_GT(sum, 0);
  // Greyscale input: 1-channel and the same grey replicated to 3 channels agree exactly.
  cv::Mat grey, grey3;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey3, cv::COLOR_GRAY2BGR);
  const DenseTensor g1 = ex.Extract(grey), g3 = ex.Extract(grey3);
  EXPECT_EQ(g1.rows, 30);
  EXPECT_EQ(g1.data, g3.data);
  // Another extractor with the same options gives the same tensor; another seed does not.
  EXPECT_EQ(BuiltinFeatureExtractor(o).Extract(img).data, a.data);
  BuiltinFeatureOptions o2 = o;
  o2.seed = 99;
  EXPECT_NE(BuiltinFeatureExtractor(o2).Extract(img).data, a.data);
  o2.channels = 64;
  o2.filter = "dog";
  const DenseTensor d = BuiltinFeatureExtractor(o2).Extract(img);
  EXPECT_EQ(d.channels, 64);
  EXPECT_EQ(d.rows, 30);
}

TEST(BuiltinFeatures, VladRetrievalFindsThePerturbedScenes) {
  BuiltinFeatureOptions o;
  o.channels = 64;
  BuiltinFeatureExtractor ex(o);
  std::vector<DenseTensor> ref, query;
  for (int s = 0; s < 6; ++s) {
    const cv::Mat img = RandomScene(100 + s, 320, 240);
    ref.push_back(ex.Extract(img));
    // Query: shifted by 6 px, darker, with noise.
    cv::Mat q;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 6, 0, 1, 3);
    cv::warpAffine(img, q, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    q.convertTo(q, -1, 0.8, 5);
    query.push_back(ex.Extract(q));
  }
  std::vector<TensorView> rv, qv;
  for (auto& t : ref) rv.push_back(t.View());
  for (auto& t : query) qv.push_back(t.View());
  VladOptions vo;
  vo.num_clusters = 8;
  const Vlad vlad = Vlad::Train(rv, vo);
  RetrievalOptions ro;
  ro.top_n = 1;
  const Retrieval r = RetrieveTopN(EncodeAll(vlad, rv), EncodeAll(vlad, qv), ro);
  int correct = 0;
  for (int q = 0; q < 6; ++q) correct += r.candidates[q][0] == q;
  EXPECT_EQ(correct, 6);
}

TEST(BuiltinFeatures, BadImagesAndOptions) {
  BuiltinFeatureExtractor ex{BuiltinFeatureOptions()};
  EXPECT_THROW(ex.Extract(cv::Mat()), InputError);
  EXPECT_THROW(ex.Extract(cv::Mat(10, 10, CV_32FC1)), InputError);
  BuiltinFeatureOptions o;
  o.filter = "sobel";
  EXPECT_THROW(o.Check(), InputError);
}

TEST(DnnFeatures, XFeatOnnx) {
  const auto shared = SharedDir();
  const auto model = shared / "models/xfeat/xfeat.onnx";
  if (shared.empty() || !std::filesystem::exists(model))
    GTEST_SKIP() << "../shared/models/xfeat/xfeat.onnx is absent: the dnn backend is not tested on XFeat";
  DnnFeatureOptions o;
  o.model = model.string();
  o.output_layer = "output";
  o.input_width = 640;
  o.input_height = 640;
  DnnFeatureExtractor ex(o);
  const DenseTensor t = ex.Extract(RandomScene(3));
  EXPECT_EQ(t.rows, 80);
  EXPECT_EQ(t.cols, 80);
  EXPECT_TRUE(t.channels == 64 || t.channels == 65) << t.channels;
  EXPECT_EQ(t.stride, 8);
  EXPECT_EQ(ex.Extract(RandomScene(3)).data, t.data);
  o.output_layer = "outptu";
  EXPECT_THROW({ DnnFeatureExtractor bad(o); }, InputError);
}

// Yolo-Fastest 1.1 (Darknet) from `dir` at 320 x 320, output `layer`.
DnnFeatureOptions YoloOptions(const std::filesystem::path& dir, const std::string& layer) {
  DnnFeatureOptions o;
  o.model = (dir / "yolo-fastest-1.1.weights").string();
  o.config = (dir / "yolo-fastest-1.1.cfg").string();
  o.output_layer = layer;
  o.input_width = 320;
  o.input_height = 320;
  return o;
}

TEST(DnnFeatures, YoloFastestDarknet) {
  const auto shared = SharedDir();
  const auto dir = shared / "models/yolo-fastest-1.1";
  if (shared.empty() || !std::filesystem::exists(dir / "yolo-fastest-1.1.weights"))
    GTEST_SKIP() << "../shared/models/yolo-fastest-1.1 is absent: the dnn backend is not tested on Darknet";
  const DenseTensor t = DnnFeatureExtractor(YoloOptions(dir, "conv_81")).Extract(RandomScene(4));
  EXPECT_EQ(t.rows, 20);
  EXPECT_EQ(t.cols, 20);
  EXPECT_EQ(t.channels, 136);
  EXPECT_EQ(t.stride, 16);
}

// One extractor shared by two threads (as janus extract and the feature store use it) must
// give every frame exactly the tensor a sequential pass gives. It did not while the output
// blob (a view of the network's buffer) was copied after the lock was released.
TEST(DnnFeatures, ConcurrentExtractionEqualsSequential) {
  const auto shared = SharedDir();
  const auto dir = shared / "models/yolo-fastest-1.1";
  if (shared.empty() || !std::filesystem::exists(dir / "yolo-fastest-1.1.weights"))
    GTEST_SKIP() << "../shared/models/yolo-fastest-1.1 is absent: concurrent dnn extraction is not tested";
  const DnnFeatureExtractor ex(YoloOptions(dir, "leaky_82"));
  constexpr int kFrames = 24;
  std::vector<cv::Mat> images;
  for (int i = 0; i < kFrames; ++i) images.push_back(RandomScene(100 + i, 320, 240));
  std::vector<DenseTensor> sequential, concurrent(kFrames);
  for (const cv::Mat& im : images) sequential.push_back(ex.Extract(im));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < kFrames; i = next++) concurrent[i] = ex.Extract(images[i]);
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_EQ(concurrent[i].data.size(), sequential[i].data.size()) << "frame " << i;
    EXPECT_TRUE(concurrent[i].data == sequential[i].data) << "frame " << i << " differs from the sequential pass";
  }
  // The frames differ from each other (a mix-up would otherwise go unseen).
  EXPECT_FALSE(sequential[0].data == sequential[1].data);
}

TEST(FeatureOptions, YamlRelativeModelPathAndTypos) {
  TempDir tmp;
  WriteFileAtomic(tmp.path() / "f.yaml", "type: dnn\ndnn:\n  model: models/x.onnx\n  input_width: 320\n");
  FeatureExtractorOptions o;
  YamlMap map(LoadYamlFile(tmp.path() / "f.yaml"), (tmp.path() / "f.yaml").string());
  ReadFeatureExtractorOptions(map, &o);
  EXPECT_EQ(o.type, "dnn");
  EXPECT_EQ(o.Backend<DnnFeatureOptions>().model, (tmp.path() / "models/x.onnx").string());
  EXPECT_EQ(o.Backend<DnnFeatureOptions>().input_width, 320);
  WriteFileAtomic(tmp.path() / "g.yaml", "type: builtin\nbuiltin:\n  chanels: 64\n");
  FeatureExtractorOptions p;
  YamlMap bad(LoadYamlFile(tmp.path() / "g.yaml"), (tmp.path() / "g.yaml").string());
  try {
    ReadFeatureExtractorOptions(bad, &p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("channels"), std::string::npos) << e.what();
  }
  WriteFileAtomic(tmp.path() / "h.yaml", "type: builtin\nbuiltin:\n  channels: 0\n");
  YamlMap zero(LoadYamlFile(tmp.path() / "h.yaml"), (tmp.path() / "h.yaml").string());
  EXPECT_THROW(ReadFeatureExtractorOptions(zero, &p), InputError);
}

TEST(DnnFeatures, MissingModelIsInputError) {
  DnnFeatureOptions o;
  o.model = "/nonexistent/model.onnx";
  EXPECT_THROW({ DnnFeatureExtractor ex(o); }, InputError);
}

TEST(NpzFeatures, LoadsSeq2SingleTensorsAndRejectsGaps) {
  TempDir tmp;
  DenseTensor t(2, 3, 4);
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = static_cast<float>(i);
  WriteSeq2SingleTensor(tmp.path() / "0000000.npz", t.View());
  WriteSeq2SingleTensor(tmp.path() / "0000001.npz", t.View());
  NpzFeatureOptions o;
  o.folder = tmp.path().string();
  NpzFeatureExtractor ex(o);
  EXPECT_EQ(ex.NumFrames(), 2);
  EXPECT_EQ(ex.Load(1).data, t.data);
  EXPECT_THROW(ex.Load(2), InputError);
  WriteSeq2SingleTensor(tmp.path() / "0000003.npz", t.View());
  EXPECT_THROW({ NpzFeatureExtractor gap(o); }, InputError);
}

TEST(FeatureStore, ExtractOnceReuseAndMap) {
  TempDir tmp;
  DatasetWriter w(tmp.path() / "ds");
  DatasetInfo info;
  info.name = "tiny";
  info.traverses = {"t0"};
  w.WriteInfo(info);
  TraverseInfo ti;
  ti.name = "t0";
  ti.num_frames = 3;
  ti.cameras = {"front"};
  w.WriteTraverse(ti);
  for (int f = 0; f < 3; ++f) w.WriteRgb("t0", "front", f, RandomScene(10 + f, 160, 128));
  const Dataset ds = Dataset::Open(tmp.path() / "ds");
  BuiltinFeatureOptions o;
  o.channels = 32;
  BuiltinFeatureExtractor ex(o);
  const auto root = tmp.path() / "store";
  const auto folder = ExtractTraverse(ds, "t0", "front", ex, root);
  const auto store = FeatureStore::Open(folder);
  ASSERT_EQ(store->num_frames(), 3);
  const TensorView v = store->Frame(2);
  EXPECT_EQ(v.rows, 8);
  EXPECT_EQ(v.cols, 10);
  const DenseTensor direct = ex.Extract(ds.ReadRgb("t0", "front", 2));
  EXPECT_TRUE(std::equal(direct.data.begin(), direct.data.end(), v.data));
  // Reused: the file is not rewritten.
  const auto mtime = std::filesystem::last_write_time(folder / "tensors.f32");
  EXPECT_EQ(ExtractTraverse(ds, "t0", "front", ex, root), folder);
  EXPECT_EQ(std::filesystem::last_write_time(folder / "tensors.f32"), mtime);
  // Another configuration gets another entry.
  o.channels = 16;
  EXPECT_NE(ExtractTraverse(ds, "t0", "front", BuiltinFeatureExtractor(o), root), folder);
  // A truncated store is an input error.
  std::filesystem::resize_file(folder / "tensors.f32", 100);
  EXPECT_THROW(FeatureStore::Open(folder), InputError);
  // Images of different sizes within a traverse: one clear error.
  w.WriteRgb("t0", "front", 1, RandomScene(5, 320, 240));
  EXPECT_THROW(ExtractTraverse(ds, "t0", "front", ex, root, true), InputError);
}

// Saves a freshly initialised learned model of the smallest useful size (32 x 32 input,
// 2-wide stages, 4 channels and global dims) as `yaml` (+ its .pt).
void SaveSmallestModel(const std::filesystem::path& yaml) {
  LearnedModelInfo info;
  info.input_width = info.input_height = 32;
  info.widths = {2, 2, 2, 2};
  info.channels = info.global_dims = 4;
  LearnedModel::Create(info, 1)->Save(yaml);
}

// The fusion weight of a facade_colour head is a key of the model YAML, not of the weights:
// editing it must change the key of the sweep units and of the cached global descriptors
// (which once held the weights' hash only), and must not change the dense tensor's key;
// editing the provenance (`training`) changes no key.
TEST(LearnedFeatures, FusionWeightKeysTheGlobalDescriptorsNotTheTensor) {
  TempDir tmp;
  const std::filesystem::path src = testing_util::SourceDir() / "models";
  std::filesystem::copy_file(src / "janus-features-v6.pt", tmp.path() / "janus-features-v6.pt");
  const std::string yaml = ReadFile(src / "janus-features-v6.yaml");
  ASSERT_NE(yaml.find("global_tensor_weight: 0.5\n"), std::string::npos);
  ASSERT_NE(yaml.find("  seed: 31\n"), std::string::npos);
  const std::filesystem::path model = tmp.path() / "m.yaml";
  WriteFileAtomic(model, yaml);
  LearnedFeatureOptions o;
  o.model = model.string();
  const std::string unit_key = o.ConfigString();
  const LearnedFeatureExtractor before(o);
  EXPECT_EQ(unit_key.find("unreadable"), std::string::npos) << unit_key;

  std::string provenance = yaml;
  provenance.replace(provenance.find("  seed: 31\n"), 11, "  seed: 32\n");
  WriteFileAtomic(model, provenance);
  EXPECT_EQ(o.ConfigString(), unit_key);
  EXPECT_EQ(LearnedFeatureExtractor(o).GlobalConfigString(), before.GlobalConfigString());

  std::string edited = yaml;
  edited.replace(edited.find("global_tensor_weight: 0.5"), 25, "global_tensor_weight: 0.75");
  WriteFileAtomic(model, edited);
  const LearnedFeatureExtractor after(o);
  EXPECT_NE(o.ConfigString(), unit_key);
  EXPECT_EQ(after.ConfigString(), before.ConfigString());  // The same tensors: the store is reused.
  EXPECT_NE(after.GlobalConfigString(), before.GlobalConfigString());
}

// colour_min_luminance: a dark image's colour part is zeros and its tensor part unchanged; a
// bright image's descriptor is exactly the ungated one; the key is refused out of range and
// where there is no tensor part to rank alone.
TEST(LearnedFeatures, DarkImagesLoseTheColourPartOnly) {
  TempDir tmp;
  const std::filesystem::path src = testing_util::SourceDir() / "models";
  std::filesystem::copy_file(src / "janus-features-v6.pt", tmp.path() / "janus-features-v6.pt");
  std::string yaml = ReadFile(src / "janus-features-v6.yaml");
  const size_t at = yaml.find("colour_min_luminance: ");
  ASSERT_NE(at, std::string::npos);
  const auto with = [&](const std::string& value) {
    std::string y = yaml;
    const size_t end = y.find('\n', at);
    y.replace(at, end - at, "colour_min_luminance: " + value);
    const std::filesystem::path p = tmp.path() / ("m" + std::to_string(std::hash<std::string>()(value)) + ".yaml");
    WriteFileAtomic(p, y);
    return p;
  };
  const auto off = LearnedModel::Load(with("0"));
  const auto gated = LearnedModel::Load(with("0.23"));
  const int colour = gated->info().HalvesDims();
  ASSERT_EQ(colour, 128);
  const cv::Mat dark(240, 320, CV_8UC3, cv::Scalar(40, 45, 50));  // Luminance 0.18.
  const cv::Mat bright = RandomScene(3, 320, 240);
  const std::vector<float> d_off = off->GlobalOfImage(dark), d_gated = gated->GlobalOfImage(dark);
  ASSERT_EQ(d_gated.size(), d_off.size());
  double colour_off = 0;
  for (int i = 0; i < colour; ++i) {
    EXPECT_EQ(d_gated[i], 0.0f) << i;
    colour_off += std::abs(d_off[i]);
  }
  EXPECT_GT(colour_off, 0.1);  // Without the key the dark image has colours.
  for (size_t i = colour; i < d_off.size(); ++i) EXPECT_EQ(d_gated[i], d_off[i]) << i;
  EXPECT_EQ(gated->GlobalOfImage(bright), off->GlobalOfImage(bright));
  for (const std::string bad : {"1", "-0.1", "nan"}) ExpectLoadRefused(with(bad), "colour_min_luminance");
}

// colour_balance grey_world: an image seen under a coloured light (each channel scaled by its
// own gain, here an orange cast: blue x 0.6, green x 0.8) gets nearly the colour part it has
// under white light, because each channel is rescaled to a grey mean; without the key the
// cast moves every hue. The tensor part is the same either way; the key is refused with
// another value and on a head without colours.
TEST(LearnedFeatures, GreyWorldUndoesAColourCast) {
  TempDir tmp;
  const std::filesystem::path src = testing_util::SourceDir() / "models";
  std::filesystem::copy_file(src / "janus-features-v6.pt", tmp.path() / "janus-features-v6.pt");
  const std::string yaml = ReadFile(src / "janus-features-v6.yaml");
  ASSERT_EQ(yaml.find("colour_balance"), std::string::npos);
  const size_t at = yaml.find("colour_min_luminance: ");
  ASSERT_NE(at, std::string::npos);
  const auto with = [&](const std::string& line, const std::string& name) {
    std::string y = yaml;
    y.insert(at, line);
    const std::filesystem::path p = tmp.path() / name;
    WriteFileAtomic(p, y);
    return p;
  };
  const auto plain = LearnedModel::Load(with("", "plain.yaml"));
  const auto balanced = LearnedModel::Load(with("colour_balance: grey_world\n", "grey.yaml"));
  const int colour = balanced->info().HalvesDims();
  ASSERT_EQ(colour, 128);
  const auto colour_cosine = [&](const std::vector<float>& a, const std::vector<float>& b) {
    double ab = 0, aa = 0, bb = 0;
    for (int i = 0; i < colour; ++i) {
      ab += a[i] * b[i];
      aa += a[i] * a[i];
      bb += b[i] * b[i];
    }
    return ab / std::sqrt(aa * bb);
  };
  for (uint64_t seed : {21, 22, 23}) {
    const cv::Mat white = RandomScene(seed, 320, 240);
    cv::Mat cast;
    cv::multiply(white, cv::Scalar(0.6, 0.8, 1.0), cast);  // BGR gains.
    const std::vector<float> pw = plain->GlobalOfImage(white), pc = plain->GlobalOfImage(cast);
    const std::vector<float> bw = balanced->GlobalOfImage(white), bc = balanced->GlobalOfImage(cast);
    // Measured (seeds 21 / 22 / 23): balanced 0.995 / 0.886 / 0.804, plain 0.623 / 0.200 /
    // 0.184. What the balance leaves is the clamp at 1 of the brightened channels and 8-bit
    // rounding, which move the flat patches of this scene across the hard hue bins.
    EXPECT_GT(colour_cosine(bw, bc), 0.75) << seed;
    EXPECT_LT(colour_cosine(pw, pc), 0.65) << seed;
    EXPECT_GT(colour_cosine(bw, bc) - colour_cosine(pw, pc), 0.3) << seed;
    for (size_t i = colour; i < pw.size(); ++i) EXPECT_EQ(bw[i], pw[i]) << i;  // The tensor part.
  }
  try {
    LearnedModel::Load(with("colour_balance: gray\n", "bad.yaml"));
    ADD_FAILURE() << "colour_balance gray accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("colour_balance"), std::string::npos) << e.what();
  }
  LearnedModelInfo no_colours;  // tensor_mean: the key has nothing to act on.
  no_colours.colour_balance = "grey_world";
  try {
    no_colours.Check();
    ADD_FAILURE() << "grey_world accepted on a tensor_mean head";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("colour_balance"), std::string::npos) << e.what();
  }
}

// A small facade_colour model with a tensor_mean part (6 x 4 cells of 8 channels at 96 x 64),
// saved as <dir>/plain.yaml, and copies of its YAML with one more key.
struct SmallColourModel {
  explicit SmallColourModel(const std::filesystem::path& dir, double colour_min_luminance = 0) : dir(dir) {
    LearnedModelInfo info = testing_util::SmallColourModelInfo();
    info.colour_min_luminance = colour_min_luminance;
    LearnedModel::Create(info, 3)->Save(plain());
    yaml = ReadFile(plain());
  }
  std::filesystem::path plain() const { return dir / "plain.yaml"; }
  // plain.yaml with "key: value" (and the lines `more`) before global_head, saved as
  // <dir>/<key><value><n>.yaml.
  std::filesystem::path With(const std::string& key, const std::string& value, const std::string& more = "") const {
    std::string y = yaml;
    y.insert(y.find("global_head: "), key + ": " + value + "\n" + more);
    const std::filesystem::path p = dir / (key + value + std::to_string(more.size()) + ".yaml");
    WriteFileAtomic(p, y);
    return p;
  }
  std::filesystem::path dir;
  std::string yaml;
};

// descriptor_pooling k: each cell of the matcher's tensor is the mean of the k x k cells
// around it in the network's own tensor (fewer at the border: only cells inside count), computed
// here by hand from the unpooled tensor; the key changes the tensor store's key (and only when
// set), and even, out-of-range values are refused naming the key.
TEST(LearnedFeatures, DescriptorPoolingIsTheMeanOfTheNeighbouringCells) {
  TempDir tmp;
  // Its tensor_mean part must read the unpooled cells.
  const SmallColourModel m(tmp.path());
  ASSERT_EQ(m.yaml.find("descriptor_pooling"), std::string::npos);  // Not written at 1.
  const auto with = [&](const std::string& value) { return m.With("descriptor_pooling", value); };
  const cv::Mat image = RandomScene(8, 96, 64);
  const auto plain_model = LearnedModel::Load(m.plain());
  const DenseTensor raw = plain_model->Extract(image);
  const std::vector<float> plain_global = plain_model->GlobalOfImage(image);
  ASSERT_EQ(raw.rows, 4);
  ASSERT_EQ(raw.cols, 6);
  const int C = raw.channels;
  for (int k : {3, 5}) {
    const auto pooled_model = LearnedModel::Load(with(std::to_string(k)));
    EXPECT_EQ(pooled_model->info().descriptor_pooling, k);
    const DenseTensor pooled = pooled_model->Extract(image);
    ASSERT_EQ(pooled.rows, raw.rows);
    ASSERT_EQ(pooled.cols, raw.cols);
    double largest_change = 0;
    for (int r = 0; r < raw.rows; ++r)
      for (int c = 0; c < raw.cols; ++c)
        for (int ch = 0; ch < C; ++ch) {
          double sum = 0;
          int n = 0;
          for (int dr = -k / 2; dr <= k / 2; ++dr)
            for (int dc = -k / 2; dc <= k / 2; ++dc) {
              const int rr = r + dr, cc = c + dc;
              if (rr < 0 || cc < 0 || rr >= raw.rows || cc >= raw.cols) continue;
              sum += raw.data[(static_cast<size_t>(rr) * raw.cols + cc) * C + ch];
              ++n;
            }
          const float got = pooled.data[(static_cast<size_t>(r) * raw.cols + c) * C + ch];
          EXPECT_NEAR(got, sum / n, 1e-5) << k << " " << r << " " << c << " " << ch;
          largest_change = std::max<double>(largest_change,
                                     std::abs(got - raw.data[(static_cast<size_t>(r) * raw.cols + c) * C + ch]));
        }
    EXPECT_GT(largest_change, 1e-3) << k;  // The pooling did something.
    // The global descriptor is the unpooled model's, given the pooled tensor or not.
    const TensorView view = pooled.View();
    EXPECT_EQ(pooled_model->GlobalOfImage(image, &view), plain_global) << k;
    EXPECT_EQ(pooled_model->GlobalOfImage(image), plain_global) << k;
    // Saved again, the key stays.
    pooled_model->Save(tmp.path() / "resaved.yaml");
    EXPECT_EQ(LearnedModel::Load(tmp.path() / "resaved.yaml")->info().descriptor_pooling, k);
  }
  LearnedFeatureOptions plain, pooled;
  plain.model = m.plain().string();
  pooled.model = with("3").string();
  EXPECT_EQ(LearnedFeatureExtractor(plain).ConfigString().find("pool"), std::string::npos);
  EXPECT_NE(LearnedFeatureExtractor(pooled).ConfigString(), LearnedFeatureExtractor(plain).ConfigString());
  for (const std::string bad : {"2", "0", "11", "-1"}) ExpectLoadRefused(with(bad), "descriptor_pooling");
  LearnedModelInfo tensor_mean;  // Its head reads the stored tensor: pooling is refused.
  tensor_mean.descriptor_pooling = 3;
  ExpectCheckRefused(tensor_mean, "descriptor_pooling");
}

// cell_context_weight w: each cell of the matcher's tensor is the network's cell followed by
// the colours of its own image half (the facade_colour branch's 64 bins, L2-normalised), scaled
// so that two cells' cosine is (1 - w) cos(cells) + w cos(colours), checked here by hand for a
// left-half cell of one image against a right-half cell of another (the pairing of opposing
// views). The colour channels give no keypoints, a dark image has none, the global descriptor
// is the plain model's, and the key changes the store key, survives a save and is range-checked.
TEST(LearnedFeatures, CellContextAppendsTheColoursOfTheCellsHalf) {
  TempDir tmp;
  const SmallColourModel m(tmp.path(), /*colour_min_luminance=*/0.23);
  ASSERT_EQ(m.yaml.find("cell_context_weight"), std::string::npos);  // Not written at 0.
  const auto with = [&](const std::string& value) { return m.With("cell_context_weight", value); };
  const auto plain = LearnedModel::Load(m.plain());
  const auto context = LearnedModel::Load(with("0.2"));
  EXPECT_DOUBLE_EQ(context->info().cell_context_weight, 0.2);
  const cv::Mat a = RandomScene(8, 96, 64), b = RandomScene(9, 96, 64);
  const DenseTensor pa = plain->Extract(a), pb = plain->Extract(b);
  const DenseTensor ca = context->Extract(a), cb = context->Extract(b);
  const int C = pa.channels, bins = 64;
  ASSERT_EQ(ca.channels, C + bins);
  EXPECT_EQ(ca.keypoint_channels, C);
  ASSERT_EQ(ca.rows, pa.rows);
  ASSERT_EQ(ca.cols, 6);
  // The network's channels are the plain model's, so are the keypoints.
  for (int i = 0; i < pa.cells(); ++i)
    for (int k = 0; k < C; ++k) ASSERT_EQ(ca.data[static_cast<size_t>(i) * (C + bins) + k], pa.data[static_cast<size_t>(i) * C + k]);
  EXPECT_EQ(ComputeKeypoints(ca.View()).cell, ComputeKeypoints(pa.View()).cell);
  // The halves' colours, from the plain model's global descriptor (its first 2 x 64 values).
  const auto half = [&](const cv::Mat& image, int h) {
    const std::vector<float> g = plain->GlobalOfImage(image);
    std::vector<double> v(g.begin() + h * bins, g.begin() + (h + 1) * bins);
    double n = 0;
    for (double x : v) n += x * x;
    for (double& x : v) x /= std::sqrt(n);
    return v;
  };
  const auto dot = [](const float* x, const float* y, int n) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += static_cast<double>(x[i]) * y[i];
    return s;
  };
  const std::vector<double> left_a = half(a, 0), right_b = half(b, 1);
  double colours = 0;
  for (int k = 0; k < bins; ++k) colours += left_a[k] * right_b[k];
  for (int r = 0; r < pa.rows; ++r)
    for (int c = 0; c < 3; ++c) {  // A left-half cell of a against a right-half cell of b.
      const int i = r * 6 + c, j = r * 6 + 5 - c;
      const float *xa = &pa.data[static_cast<size_t>(i) * C], *xb = &pb.data[static_cast<size_t>(j) * C];
      const double cos_cells = dot(xa, xb, C) / std::sqrt(dot(xa, xa, C) * dot(xb, xb, C));
      const float *ya = &ca.data[static_cast<size_t>(i) * (C + bins)], *yb = &cb.data[static_cast<size_t>(j) * (C + bins)];
      const double cos_context = dot(ya, yb, C + bins) / std::sqrt(dot(ya, ya, C + bins) * dot(yb, yb, C + bins));
      EXPECT_NEAR(cos_context, 0.8 * cos_cells + 0.2 * colours, 1e-5) << r << " " << c;
    }
  // A dark image (below colour_min_luminance) has no colour part.
  const cv::Mat dark = a * 0.1;
  const DenseTensor cd = context->Extract(dark);
  for (int i = 0; i < cd.cells(); ++i)
    for (int k = C; k < C + bins; ++k) ASSERT_EQ(cd.data[static_cast<size_t>(i) * (C + bins) + k], 0.f);
  // The global descriptor is the plain model's, given the extended tensor or not.
  const TensorView view = ca.View(), plain_view = pa.View();
  EXPECT_EQ(context->GlobalOfImage(a, &view), plain->GlobalOfImage(a, &plain_view));
  EXPECT_EQ(context->GlobalOfImage(a), plain->GlobalOfImage(a));
  context->Save(tmp.path() / "resaved.yaml");
  EXPECT_DOUBLE_EQ(LearnedModel::Load(tmp.path() / "resaved.yaml")->info().cell_context_weight, 0.2);
  LearnedFeatureOptions po, co;
  po.model = m.plain().string();
  co.model = with("0.2").string();
  EXPECT_EQ(LearnedFeatureExtractor(po).ConfigString().find("context"), std::string::npos);
  EXPECT_NE(LearnedFeatureExtractor(co).ConfigString().find("context=0.2"), std::string::npos);
  for (const std::string bad : {"1", "-0.1", "1.5", ".nan"}) ExpectLoadRefused(with(bad), "cell_context_weight");
  LearnedModelInfo tensor_mean;  // No colour branch: nothing to append.
  tensor_mean.cell_context_weight = 0.1;
  ExpectCheckRefused(tensor_mean, "cell_context_weight");
}

// The mean of half h's (0 left, 1 right) unit cells of a tensor's first C channels, by hand,
// L2-normalised.
std::vector<double> HalfMeanByHand(const DenseTensor& t, int C, int h) {
  std::vector<double> mean(C, 0.0);
  for (int r = 0; r < t.rows; ++r)
    for (int c = h * t.cols / 2; c < (h + 1) * t.cols / 2; ++c) {
      const float* x = &t.data[(static_cast<size_t>(r) * t.cols + c) * t.channels];
      double xx = 0;
      for (int k = 0; k < C; ++k) xx += static_cast<double>(x[k]) * x[k];
      for (int k = 0; k < C; ++k) mean[k] += x[k] / std::sqrt(xx);
    }
  double n = 0;
  for (double x : mean) n += x * x;
  for (double& x : mean) x /= std::sqrt(n);
  return mean;
}

// cell_half_mean_weight v (with cell_context_weight w): each cell of the matcher's tensor is the
// network's cell, then its half's colours, then the mean of its own image half's unit cells
// (L2-normalised), scaled so that two cells' cosine is (1 - w - v) cos(cells) + w cos(colours) +
// v cos(half means), checked here by hand from the plain model's tensor for a left-half cell of
// one image against a right-half cell of another. A dark image loses its colours but keeps its
// half means; the key works without the colours and with a tensor_mean head too, keeps the plain model's keypoints and
// global descriptor, changes the store key, survives a save and is range-checked.
TEST(LearnedFeatures, CellHalfMeanAppendsTheMeanCellOfTheCellsHalf) {
  TempDir tmp;
  const SmallColourModel m(tmp.path(), /*colour_min_luminance=*/0.23);
  ASSERT_EQ(m.yaml.find("cell_half_mean_weight"), std::string::npos);  // Not written at 0.
  const auto plain = LearnedModel::Load(m.plain());
  const auto both = LearnedModel::Load(m.With("cell_half_mean_weight", "0.3", "cell_context_weight: 0.2\n"));
  const auto means_only = LearnedModel::Load(m.With("cell_half_mean_weight", "0.3"));
  EXPECT_DOUBLE_EQ(both->info().cell_half_mean_weight, 0.3);
  const cv::Mat a = RandomScene(8, 96, 64), b = RandomScene(9, 96, 64), dark = a * 0.1;
  const DenseTensor pa = plain->Extract(a), pb = plain->Extract(b), pd = plain->Extract(dark);
  const int C = pa.channels, bins = 64, cols = pa.cols;
  ASSERT_EQ(cols, 6);
  const auto dot = [](const auto* x, const auto* y, int n) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += static_cast<double>(x[i]) * y[i];
    return s;
  };
  const auto cosine = [&](const float* x, const float* y, int n) { return dot(x, y, n) / std::sqrt(dot(x, x, n) * dot(y, y, n)); };
  const std::vector<double> mean_left_a = HalfMeanByHand(pa, C, 0), mean_right_b = HalfMeanByHand(pb, C, 1);
  const double cos_means = dot(mean_left_a.data(), mean_right_b.data(), C);
  // The halves' colours, from the plain model's global descriptor (its first 2 x 64 values).
  const std::vector<float> ga = plain->GlobalOfImage(a), gb = plain->GlobalOfImage(b);
  const double colours = cosine(ga.data(), gb.data() + bins, bins);  // Left of a, right of b.
  const DenseTensor ba = both->Extract(a), bb = both->Extract(b), bd = both->Extract(dark);
  const DenseTensor ma = means_only->Extract(a), mb = means_only->Extract(b);
  const int D = C + bins + C;
  ASSERT_EQ(ba.channels, D);
  ASSERT_EQ(ma.channels, 2 * C);
  EXPECT_EQ(ba.keypoint_channels, C);
  EXPECT_EQ(ma.keypoint_channels, C);
  for (int i = 0; i < pa.cells(); ++i)
    for (int k = 0; k < C; ++k) {
      ASSERT_EQ(ba.data[static_cast<size_t>(i) * D + k], pa.data[static_cast<size_t>(i) * C + k]);
      ASSERT_EQ(ma.data[static_cast<size_t>(i) * 2 * C + k], pa.data[static_cast<size_t>(i) * C + k]);
    }
  EXPECT_EQ(ComputeKeypoints(ba.View()).cell, ComputeKeypoints(pa.View()).cell);
  EXPECT_EQ(ComputeKeypoints(ma.View()).cell, ComputeKeypoints(pa.View()).cell);
  for (int r = 0; r < pa.rows; ++r)
    for (int c = 0; c < 3; ++c) {  // A left-half cell of a against a right-half cell of b.
      const int i = r * cols + c, j = r * cols + cols - 1 - c;
      const double cos_cells = cosine(&pa.data[static_cast<size_t>(i) * C], &pb.data[static_cast<size_t>(j) * C], C);
      EXPECT_NEAR(cosine(&ba.data[static_cast<size_t>(i) * D], &bb.data[static_cast<size_t>(j) * D], D),
                  0.5 * cos_cells + 0.2 * colours + 0.3 * cos_means, 1e-5)
          << r << " " << c;
      EXPECT_NEAR(cosine(&ma.data[static_cast<size_t>(i) * 2 * C], &mb.data[static_cast<size_t>(j) * 2 * C], 2 * C),
                  0.7 * cos_cells + 0.3 * cos_means, 1e-5)
          << r << " " << c;
    }
  // A dark image: no colours, its own half means, each cell's part scaled to sqrt(0.3 / 0.5) of its norm.
  const std::vector<double> mean_right_dark = HalfMeanByHand(pd, C, 1);
  for (int r = 0; r < pd.rows; ++r)
    for (int c = 3; c < cols; ++c) {
      const size_t i = static_cast<size_t>(r) * cols + c;
      const double n = std::sqrt(dot(&pd.data[i * C], &pd.data[i * C], C));
      for (int k = 0; k < bins; ++k) ASSERT_EQ(bd.data[i * D + C + k], 0.f);
      for (int k = 0; k < C; ++k)
        EXPECT_NEAR(bd.data[i * D + C + bins + k], n * std::sqrt(0.3 / 0.5) * mean_right_dark[k], 1e-5 * n);
    }
  // The global descriptor is the plain model's, given the extended tensor or not.
  const TensorView view = ba.View(), plain_view = pa.View();
  EXPECT_EQ(both->GlobalOfImage(a, &view), plain->GlobalOfImage(a, &plain_view));
  EXPECT_EQ(both->GlobalOfImage(a), plain->GlobalOfImage(a));
  both->Save(tmp.path() / "resaved.yaml");
  EXPECT_DOUBLE_EQ(LearnedModel::Load(tmp.path() / "resaved.yaml")->info().cell_half_mean_weight, 0.3);
  LearnedFeatureOptions po, mo;
  po.model = m.plain().string();
  mo.model = m.With("cell_half_mean_weight", "0.3").string();
  EXPECT_EQ(LearnedFeatureExtractor(po).ConfigString().find("half_mean"), std::string::npos);
  EXPECT_NE(LearnedFeatureExtractor(mo).ConfigString().find("half_mean=0.3"), std::string::npos);
  // A tensor_mean model may have the key: its global descriptor reads the network's channels.
  LearnedModelInfo tensor_mean;
  tensor_mean.input_width = 96;
  tensor_mean.input_height = 64;
  tensor_mean.widths = {4, 4, 8, 8};
  tensor_mean.channels = 8;
  tensor_mean.global_dims = 8;
  LearnedModel::Create(tensor_mean, 5)->Save(tmp.path() / "tm.yaml");
  tensor_mean.cell_half_mean_weight = 0.3;
  LearnedModel::Create(tensor_mean, 5)->Save(tmp.path() / "tm_means.yaml");
  const auto tm_plain = LearnedModel::Load(tmp.path() / "tm.yaml");
  const auto tm_means = LearnedModel::Load(tmp.path() / "tm_means.yaml");
  const DenseTensor tp = tm_plain->Extract(a), tq = tm_means->Extract(a);
  ASSERT_EQ(tq.channels, 2 * C);
  EXPECT_EQ(tm_means->Global(tq.View()), tm_plain->Global(tp.View()));
  for (const auto& [bad, more] : std::vector<std::pair<std::string, std::string>>{
           {"1", ""}, {"-0.1", ""}, {".nan", ""}, {"0.8", "cell_context_weight: 0.2\n"}})
    ExpectLoadRefused(m.With("cell_half_mean_weight", bad, more), "cell_half_mean_weight");
}

// global_half_mean_weight h: the global descriptor is the plain model's scaled by sqrt(1 - h),
// followed by sqrt(h) [left half mean, right half mean] / sqrt(2) (the means of each half's unit
// cells, checked by hand), unit length; a dark image's is its half means alone. Exchanging
// halves exchanges the colours' and the means' halves and leaves the tensor_mean part; the
// result is the same given the (extended) tensor or not; the tensor store key stays, the global
// one changes; the key survives a save and is range-checked.
TEST(LearnedFeatures, GlobalHalfMeansFollowTheDescriptorAndDescribeDarkImagesAlone) {
  TempDir tmp;
  const SmallColourModel m(tmp.path(), /*colour_min_luminance=*/0.23);
  ASSERT_EQ(m.yaml.find("global_half_mean_weight"), std::string::npos);  // Not written at 0.
  const auto plain = LearnedModel::Load(m.plain());
  const std::filesystem::path with_path = m.With("global_half_mean_weight", "0.3", "cell_half_mean_weight: 0.2\n");
  const auto with = LearnedModel::Load(with_path);
  const int C = plain->info().channels, G = plain->info().global_dims, bins = 64;
  EXPECT_EQ(with->info().GlobalDescriptorDims(), G + 2 * C);
  EXPECT_EQ(plain->info().GlobalDescriptorDims(), G);
  const auto norm = [](const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += static_cast<double>(x) * x;
    return std::sqrt(s);
  };
  const cv::Mat a = RandomScene(8, 96, 64), dark = a * 0.1;
  for (const cv::Mat* image : {&a, &dark}) {
    const bool is_dark = image == &dark;
    const std::vector<float> p = plain->GlobalOfImage(*image), g = with->GlobalOfImage(*image);
    ASSERT_EQ(g.size(), static_cast<size_t>(G + 2 * C));
    const double rest = is_dark ? 0.0 : std::sqrt(0.7), halves = (is_dark ? 1.0 : std::sqrt(0.3)) / std::sqrt(2.0);
    for (int i = 0; i < G; ++i) EXPECT_NEAR(g[i], rest * p[i], 1e-6) << is_dark << " " << i;
    const DenseTensor cells = plain->Extract(*image);
    for (int h = 0; h < 2; ++h) {
      const std::vector<double> mean = HalfMeanByHand(cells, C, h);
      for (int k = 0; k < C; ++k) EXPECT_NEAR(g[G + h * C + k], halves * mean[k], 1e-6) << is_dark << " " << h << " " << k;
    }
    EXPECT_NEAR(norm(g), 1.0, 1e-5) << is_dark;
    // Given the tensor of Extract (with the cell half means after the network's channels): the same.
    const DenseTensor t = with->Extract(*image);
    ASSERT_EQ(t.channels, 2 * C);
    const TensorView view = t.View();
    const std::vector<float> given = with->GlobalOfImage(*image, &view);
    ASSERT_EQ(given.size(), g.size());
    double largest = 0;
    for (size_t i = 0; i < g.size(); ++i) largest = std::max<double>(largest, std::abs(given[i] - g[i]));
    EXPECT_LT(largest, 1e-6) << is_dark;
    const TensorView plain_view = cells.View();  // The plain model given its tensor: the first part.
    const std::vector<float> plain_given = plain->GlobalOfImage(*image, &plain_view);
    for (int i = 0; i < G; ++i) EXPECT_EQ(given[i], static_cast<float>(rest * plain_given[i])) << is_dark << " " << i;
  }
  // Exchanging halves: the colours' halves and the means' halves, not the tensor_mean part.
  const std::vector<float> g = with->GlobalOfImage(a);
  std::vector<float> x = g;
  with->ExchangeHalves(x.data());
  for (int k = 0; k < bins; ++k) {
    EXPECT_EQ(x[k], g[bins + k]);
    EXPECT_EQ(x[bins + k], g[k]);
  }
  for (int i = 2 * bins; i < G; ++i) EXPECT_EQ(x[i], g[i]);
  for (int k = 0; k < C; ++k) {
    EXPECT_EQ(x[G + k], g[G + C + k]);
    EXPECT_EQ(x[G + C + k], g[G + k]);
  }
  // What retrieval stores for a traverse (a bright and a dark frame), halves exchanged: the
  // descriptors above, all GlobalDescriptorDims() of them.
  const std::filesystem::path root = tmp.path() / "ds";
  testing_util::WriteDatasetHeader(root, "a", 2, "tiny");
  {
    DatasetWriter w(root);
    MountedCamera mc;
    mc.name = "front";
    mc.camera = Camera::FromHorizontalFov(96, 64, 90);
    w.WriteCalib("a", mc);
    std::vector<FramePose> poses(2);
    poses[1].frame = 1;
    w.WritePoses("a", poses);
    w.WriteRgb("a", "front", 0, a);
    w.WriteRgb("a", "front", 1, dark);
  }
  const Dataset ds = Dataset::Open(root);
  std::vector<DenseTensor> frames;
  MatchTraverse mt;
  mt.name = "a";
  mt.dataset = &ds;
  mt.traverse = "a";
  mt.camera = "front";
  for (int f = 0; f < 2; ++f) frames.push_back(with->Extract(ds.ReadRgb("a", "front", f)));
  for (const DenseTensor& t : frames) mt.tensors.push_back(t.View());
  const GlobalDescriptors stored = LearnedGlobalDescriptors(*with, mt, 2, /*exchange_halves=*/true);
  ASSERT_EQ(stored.rows.rows(), 2);
  ASSERT_EQ(stored.rows.cols(), G + 2 * C);
  for (int f = 0; f < 2; ++f) {
    std::vector<float> expected = with->GlobalOfImage(ds.ReadRgb("a", "front", f), &mt.tensors[f]);
    with->ExchangeHalves(expected.data());
    for (int d = 0; d < G + 2 * C; ++d) EXPECT_EQ(stored.rows(f, d), expected[d]) << f << " " << d;
  }
  // The tensors are those of the model without the key; the global descriptors are not.
  LearnedFeatureOptions wo, mo;
  wo.model = m.With("cell_half_mean_weight", "0.2").string();
  mo.model = with_path.string();
  EXPECT_EQ(LearnedFeatureExtractor(mo).ConfigString(), LearnedFeatureExtractor(wo).ConfigString());
  EXPECT_NE(LearnedFeatureExtractor(mo).GlobalConfigString(), LearnedFeatureExtractor(wo).GlobalConfigString());
  with->Save(tmp.path() / "resaved.yaml");
  EXPECT_DOUBLE_EQ(LearnedModel::Load(tmp.path() / "resaved.yaml")->info().global_half_mean_weight, 0.3);
  for (const std::string bad : {"1", "-0.1", ".nan"})
    ExpectLoadRefused(m.With("global_half_mean_weight", bad), "global_half_mean_weight");
  LearnedModelInfo tensor_mean;  // Its descriptor has no halves to exchange.
  tensor_mean.global_half_mean_weight = 0.3;
  ExpectCheckRefused(tensor_mean, "global_half_mean_weight");
}

// The feature store keeps a tensor's keypoint channels: written to header.yaml only when they
// are fewer than its channels, read back into every frame, and refused out of range.
TEST(FeatureStore, KeypointChannelsAreKeptAndChecked) {
  TempDir tmp;
  const std::filesystem::path folder = tmp.path() / "entry";
  FeatureStoreHeader header;
  header.num_frames = 2;
  header.source = "test";
  WriteFeatureStore(folder, header, [](int f) {
    DenseTensor t(2, 3, 5);
    t.keypoint_channels = 4;
    for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = static_cast<float>(f * 100 + i);
    return t;
  });
  const std::string text = ReadFile(folder / "header.yaml");
  EXPECT_NE(text.find("keypoint_channels: 4"), std::string::npos) << text;
  const auto store = FeatureStore::Open(folder);
  EXPECT_EQ(store->Frame(1).keypoint_channels, 4);
  EXPECT_EQ(store->Frame(1).KeypointChannels(), 4);
  EXPECT_EQ(store->Frame(1).data[7], 107.f);
  // A plain tensor writes no key.
  WriteFeatureStore(tmp.path() / "plain", header, [](int) { return DenseTensor(2, 3, 5); });
  EXPECT_EQ(ReadFile(tmp.path() / "plain" / "header.yaml").find("keypoint_channels"), std::string::npos);
  EXPECT_EQ(FeatureStore::Open(tmp.path() / "plain")->Frame(0).KeypointChannels(), 5);
  for (const std::string bad : {"6", "-1"}) {
    std::string edited = text;
    edited.replace(edited.find("keypoint_channels: 4"), 20, "keypoint_channels: " + bad);
    WriteFileAtomic(folder / "header.yaml", edited);
    try {
      FeatureStore::Open(folder);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("header.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("keypoint_channels"), std::string::npos) << what;
    }
  }
}

// A model YAML whose weights pass the size:hash check but which describes a far larger
// network (here four 4096-wide stages: 3 GB of parameters for a file of a few KB) is refused
// before the network is built; out-of-range normalisation is refused at the key.
TEST(LearnedModelFile, DescriptionLargerThanItsWeightsIsRefusedBeforeAllocating) {
  TempDir tmp;
  SaveSmallestModel(tmp.path() / "m.yaml");
  ASSERT_NO_THROW(LearnedModel::Load(tmp.path() / "m.yaml"));
  const std::string yaml = ReadFile(tmp.path() / "m.yaml");
  auto error_with = [&](const std::string& from, const std::string& to) -> std::string {
    std::string y = yaml;
    const size_t at = y.find(from);
    if (at == std::string::npos) return "no '" + from + "' in the YAML";
    y.replace(at, from.size(), to);
    WriteFileAtomic(tmp.path() / "m.yaml", y);
    try {
      LearnedModel::Load(tmp.path() / "m.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string big = error_with("widths: [2, 2, 2, 2]", "widths: [4096, 4096, 4096, 4096]");
  EXPECT_NE(big.find("m.pt: weights do not fit the architecture described by"), std::string::npos) << big;
  EXPECT_NE(big.find("it has 755126305 values (3020505220 bytes)"), std::string::npos) << big;
  EXPECT_NE(big.find("Violated constraint: the weights hold every value"), std::string::npos) << big;
  const std::string wide = error_with("widths: [2, 2, 2, 2]", "widths: [2, 2, 100000, 2]");
  EXPECT_NE(wide.find("key 'widths'"), std::string::npos) << wide;
  const std::string std0 = error_with("std: [0.22900000000000001", "std: [1e-300");
  EXPECT_NE(std0.find("key 'std'"), std::string::npos) << std0;
}

// The InputError of loading the smallest model with `weights` beside a YAML that gives their
// own size:hash (as a YAML written for them would say), "" when they load.
std::string ErrorOfWeights(const std::string& weights) {
  TempDir tmp;
  SaveSmallestModel(tmp.path() / "m.yaml");
  std::string yaml = ReadFile(tmp.path() / "m.yaml");
  const size_t k = yaml.find("weights_id: ") + 12;
  yaml.replace(k, yaml.find('\n', k) - k, LearnedWeightsId(weights));
  WriteFileAtomic(tmp.path() / "m.yaml", yaml);
  WriteFileAtomic(tmp.path() / "m.pt", weights);
  try {
    LearnedModel::Load(tmp.path() / "m.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The same with the weights of fuzz seed `seed_name` (fuzz/corpus/model/; its first byte, 1,
// is the target's mode: weights beside a YAML with their own size:hash).
std::string ErrorOfSeedWeights(const std::string& seed_name) {
  const std::string seed = ReadFile(testing_util::SourceDir() / "fuzz/corpus/model" / seed_name);
  EXPECT_EQ(seed[0], 1);
  return ErrorOfWeights(seed.substr(1));
}

// data.pkl of the smallest model's own weights with its first memo id (BINPUT 0 after the
// top-level class, "\nq\0") made 7, in place: the zip is unchanged, the pickle walk must
// refuse it (libtorch's unpickler reserves room for 2 x id + 1 memo entries: up to 8 G of them
// for a 4-byte id). The unchanged weights load.
TEST(LearnedModelFile, PickleWithOutOfOrderMemoIdsIsRefused) {
  TempDir tmp;
  SaveSmallestModel(tmp.path() / "m.yaml");
  std::string weights = ReadFile(tmp.path() / "m.pt");
  EXPECT_EQ(ErrorOfWeights(weights), "");
  const size_t pickle = weights.find("\x80\x02" "c__torch__\nModule\nq", weights.find("archive/data.pkl"));
  ASSERT_NE(pickle, std::string::npos);
  const size_t id = pickle + std::string("\x80\x02" "c__torch__\nModule\nq").size();
  ASSERT_EQ(weights[id], '\0');
  weights[id] = 7;
  const std::string e = ErrorOfWeights(weights);
  EXPECT_NE(e.find("m.pt: not a readable weights archive: entry archive/data.pkl: pickle BINPUT of memo id 7 "
                   "where the next id is 0"),
            std::string::npos)
      << e;
}

// Found by fuzz/model: an archive with a corrupt code/ entry made libtorch throw
// torch::jit::ErrorReport, which is no c10::Error: it ended the process (std::terminate);
// another (session 13) crashed libtorch's TorchScript type parser with SIGSEGV. libtorch
// now never sees TorchScript code that janus did not write itself: every entry but data.pkl
// and data/<n> must equal what this libtorch writes for the architecture.
TEST(LearnedModelFile, ArchiveCodeOtherThanJanusOwnIsRefusedBeforeLibtorchParsesIt) {
  for (const char* seed : {"regression-jit-error-report.seed", "regression-torchscript-type-parser-segv.seed"}) {
    const std::string e = ErrorOfSeedWeights(seed);
    EXPECT_NE(e.find("m.pt: not janus weights: entry archive/code/"), std::string::npos) << seed << ": " << e;
    EXPECT_NE(e.find("is not what janus writes for this architecture"), std::string::npos) << seed << ": " << e;
  }
}

// Found by fuzz/model (session 13): an 18 KB archive whose data.pkl declares a string of
// 1.3 GB (1308622860 bytes): libtorch's unpickler reserved it (1.4 GB resident) before
// finding the pickle shorter. The pickle is walked first (matcher/torch_model_file.cc
// CheckPickle) and the file refused naming the entry, the opcode and the bytes left.
TEST(LearnedModelFile, PickleDeclaringMoreThanItHoldsIsRefusedBeforeLibtorchReadsIt) {
  const std::string e = ErrorOfSeedWeights("regression-pickle-string-length.seed");
  EXPECT_NE(e.find("m.pt: not a readable weights archive: entry archive/data.pkl: pickle opcode string at byte"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("needs 1308622860 bytes"), std::string::npos) << e;
}

// Found by fuzz/model (session 13): two bytes changed in data.pkl gave proj.weight (16
// values) a storage offset of 238 in a storage of 64 bytes. It passed the shape check and
// loaded; the first use of the layer threw from inside libtorch (Linear::forward ->
// as_strided), ending the process, and a layer that does not check would read past the
// storage. A stored tensor must now also have the module's type, be contiguous and lie
// inside its storage.
TEST(LearnedModelFile, StoredTensorOutsideItsStorageIsRefused) {
  const std::string e = ErrorOfSeedWeights("regression-weights-strides.seed");
  EXPECT_NE(e.find("m.pt: weights do not fit the architecture described by"), std::string::npos) << e;
  EXPECT_NE(e.find("parameter proj.weight: stored past the end of its storage (offset 238, 16 values, storage "
                   "of 64 bytes)"),
            std::string::npos)
      << e;
}

}  // namespace

}  // namespace janus
