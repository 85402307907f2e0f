// The feature extractor registry: the built-in backends listed, an unknown type named
// with the known ones, a backend registered by the test created by name from its own YAML
// sub-map; every backend's ConfigString pinned (it is hashed into feature-store,
// stage-cache and sweep-unit keys, so a change would silently orphan or mix cached
// results) and the YAML round trip Emit -> Read.
#include <algorithm>
#include <mutex>
#include <string>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "matcher/builtin_features.h"
#include "matcher/feature_extractor.h"
#include "matcher/npz_features.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing::HasSubstr;
using testing_util::TempDir;

class ConstantFeatureExtractor;

// A backend that exists only in this test: every tensor entry is `value`.
struct ConstantFeatureOptions : FeatureBackendOptionsFor<ConstantFeatureOptions, ConstantFeatureExtractor> {
  static constexpr const char* kBackend = "test_constant";
  double value = 1;   // Every entry of the tensor.
  std::string file;   // A path, to see it resolved like the real backends' model files.

  void Read(YamlMap& map, const std::filesystem::path& base) override {
    map.Get("value", &value);
    ReadFeaturePath(map, "file", base, &file);
  }
  void Emit(YAML::Emitter& e) const override {
    e << YAML::Key << "value" << YAML::Value << value << YAML::Key << "file" << YAML::Value << file;
  }
  void Check() const override { JANUS_CHECK_OPTION(ConstantFeatureOptions, value, value >= 0); }
  std::string ConfigString() const override { return "test_constant;value=" + std::to_string(value) + ";file=" + file; }
};

class ConstantFeatureExtractor : public FeatureExtractor {
 public:
  explicit ConstantFeatureExtractor(const ConstantFeatureOptions& options) : options_(options) { options_.Check(); }
  std::string Name() const override { return "test_constant"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  DenseTensor Extract(const cv::Mat& image) const override {
    DenseTensor t(image.rows / 16, image.cols / 16, 2);
    std::fill(t.data.begin(), t.data.end(), static_cast<float>(options_.value));
    return t;
  }

 private:
  ConstantFeatureOptions options_;
};

void RegisterTestBackend() {
  static std::once_flag once;
  std::call_once(once, [] {
    FeatureExtractorBackends();  // The built-in ones first, whatever order the tests run in.
    RegisterFeatureExtractor<ConstantFeatureOptions>();
  });
}

FeatureExtractorOptions ReadYaml(const std::string& text, const std::string& file = "features.yaml",
                                 bool paths_relative_to_file = true) {
  YamlMap map(LoadYamlString(text, file), file);
  FeatureExtractorOptions o;
  ReadFeatureExtractorOptions(map, &o, paths_relative_to_file);
  return o;
}

FeatureExtractorOptions OfType(const std::string& type) {
  FeatureExtractorOptions o;
  o.type = type;
  return o;
}

std::string EmitYaml(const FeatureExtractorOptions& o) {
  YAML::Emitter e;
  EmitFeatureExtractorOptions(e, o);
  return e.c_str();
}

// The strings the code gave before the backends owned their options.
TEST(FeatureConfigString, DefaultsOfEveryBackendArePinned) {
  EXPECT_EQ(FeatureExtractorOptions().ConfigString(),
            "builtin;v1;C=256;stride=16;width=320;levels=4;orient=8;filter=gabor;colour=1;cw=0.5;seed=1");
  EXPECT_EQ(OfType("builtin").ConfigString(), FeatureExtractorOptions().ConfigString());
  EXPECT_EQ(OfType("dnn").ConfigString(),
            "dnn;v2;model=;config=;layer=;in=640x480;scale=0.00392157;mean=0,0,0;swap_rb=1;stride=0");
  EXPECT_EQ(OfType("npz").ConfigString(), "npz;folder=;stride=16");
  // The committed model's weights and description: a new committed model (models/janus-features-v14),
  // or an edit of its YAML outside `training`, changes this on purpose.
  EXPECT_EQ(OfType("learned").ConfigString(),
            "learned;model=models/janus-features-v14.yaml;weights=3934334:990f0cfdbb712576;description=3492:b55aa18273e61a8c");
}

TEST(FeatureConfigString, EveryKeyOfEveryBackendIsPinned) {
  EXPECT_EQ(ReadYaml("type: builtin\nbuiltin: {channels: 64, stride: 8, working_width: 0, pyramid_levels: 3,"
                     " orientations: 6, filter: dog, colour: false, colour_weight: 0.25, seed: 7}")
                .ConfigString(),
            "builtin;v1;C=64;stride=8;width=0;levels=3;orient=6;filter=dog;colour=0;cw=0.25;seed=7");
  EXPECT_EQ(ReadYaml("type: dnn\ndnn: {model: m/x.onnx, config: m/x.cfg, output_layer: conv5, input_width: 320,"
                     " input_height: 240, scale: 0.5, mean_r: 1, mean_g: 2.5, mean_b: 3, swap_rb: false,"
                     " stride: 8}",
                     "cfg/features.yaml")
                .ConfigString(),
            "dnn;v2;model=cfg/m/x.onnx;config=cfg/m/x.cfg;layer=conv5;in=320x240;scale=0.5;mean=1,2.5,3;"
            "swap_rb=0;stride=8");
  // A sweep's features block: paths stay relative to the current directory.
  EXPECT_EQ(ReadYaml("type: dnn\ndnn: {model: m/x.onnx}", "cfg/sweep.yaml", false).ConfigString(),
            "dnn;v2;model=m/x.onnx;config=;layer=;in=640x480;scale=0.00392157;mean=0,0,0;swap_rb=1;stride=0");
  EXPECT_EQ(ReadYaml("type: npz\nnpz: {folder: /data/kpDesc_C5Tensor/t0, stride: 32}").ConfigString(),
            "npz;folder=/data/kpDesc_C5Tensor/t0;stride=32");
  TempDir tmp;
  WriteFileAtomic(tmp.path() / "m.yaml", "weights_id: 123:abc\n");
  EXPECT_EQ(ReadYaml("type: learned\nlearned: {model: m.yaml}", (tmp.path() / "f.yaml").string()).ConfigString(),
            "learned;model=" + (tmp.path() / "m.yaml").string() + ";weights=123:abc;description=19:a4e66e79f127cb90");
  EXPECT_EQ(ReadYaml("type: learned\nlearned: {model: /nonexistent/m.yaml}").ConfigString(),
            "learned;model=/nonexistent/m.yaml;weights=unreadable;description=unreadable");
}

TEST(FeatureOptions, EmitReadRoundTripKeepsConfigString) {
  TempDir tmp;
  WriteFileAtomic(tmp.path() / "m.yaml", "weights_id: 123:abc\n");
  const std::string file = (tmp.path() / "f.yaml").string();
  for (const FeatureExtractorOptions& o :
       {FeatureExtractorOptions(), OfType("learned"),
        ReadYaml("type: builtin\nbuiltin: {channels: 64, colour_weight: 0.3, filter: dog, seed: 9}"),
        ReadYaml("type: dnn\ndnn: {model: /m/x.onnx, config: /m/x.cfg, mean_g: 2.5, swap_rb: false}"),
        ReadYaml("type: npz\nnpz: {folder: /t0, stride: 32}"),
        ReadYaml("type: learned\nlearned: {model: m.yaml}", file)}) {
    const std::string yaml = EmitYaml(o);
    // Read back from a file without folder: the emitted paths are taken as they are.
    const FeatureExtractorOptions back = ReadYaml(yaml);
    EXPECT_EQ(back.type, o.type) << yaml;
    EXPECT_EQ(back.ConfigString(), o.ConfigString()) << yaml;
    EXPECT_EQ(EmitYaml(back), yaml);
  }
}

TEST(FeatureRegistry, EveryBuiltinBackendIsListedInRegistrationOrder) {
  const std::vector<std::string> names = FeatureExtractorBackends();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4),
            (std::vector<std::string>{"builtin", "dnn", "npz", "learned"}));
}

TEST(FeatureRegistry, UnknownTypeIsInputErrorNamingTheKnownBackends) {
  const FeatureExtractorOptions o = OfType("nope");
  try {
    o.Check();
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("FeatureExtractorOptions::type = nope"));
    EXPECT_THAT(e.what(), HasSubstr("builtin, dnn, npz, learned"));
  }
  EXPECT_THROW(FeatureExtractor::Create(o), InputError);
  EXPECT_THROW(o.ConfigString(), InputError);
  try {
    ReadYaml("type: nope\n", "f.yaml");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("f.yaml:1: key 'type'"));
    EXPECT_THAT(e.what(), HasSubstr("builtin, dnn, npz, learned"));
  }
  try {
    DefaultFeatureBackendOptions("nope");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown feature extractor 'nope' (known: builtin, dnn, npz, learned"));
  }
}

TEST(FeatureRegistry, RegisteredBackendIsCreatedByNameFromItsSubMap) {
  RegisterTestBackend();
  const std::vector<std::string> names = FeatureExtractorBackends();
  EXPECT_EQ(std::count(names.begin(), names.end(), "test_constant"), 1);
  const FeatureExtractorOptions o =
      ReadYaml("type: test_constant\ntest_constant: {value: 3, file: data/x.bin}\n", "cfg/f.yaml");
  EXPECT_EQ(o.Backend<ConstantFeatureOptions>().value, 3);
  EXPECT_EQ(o.Backend<ConstantFeatureOptions>().file, "cfg/data/x.bin");
  EXPECT_EQ(o.ConfigString(), "test_constant;value=3.000000;file=cfg/data/x.bin");
  const std::unique_ptr<FeatureExtractor> ex = FeatureExtractor::Create(o);
  ASSERT_NE(ex, nullptr);
  EXPECT_EQ(ex->Name(), "test_constant");
  EXPECT_EQ(ex->Capabilities().precomputed, nullptr);
  const DenseTensor t = ex->Extract(cv::Mat(32, 48, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_EQ(t.rows, 2);
  EXPECT_EQ(t.cols, 3);
  EXPECT_EQ(t.data[5], 3.0f);
  // Its YAML round trip, its key check (did-you-mean) and its constraints, like any backend's.
  EXPECT_EQ(ReadYaml(EmitYaml(o)).ConfigString(), o.ConfigString());
  EXPECT_THAT([] { ReadYaml("type: builtin\ntest_constant: {valeu: 3}\n"); },
              testing::ThrowsMessage<InputError>(HasSubstr("did you mean 'value'")));
  EXPECT_THAT([] { ReadYaml("type: test_constant\ntest_constant: {value: -1}\n", "f.yaml"); },
              testing::ThrowsMessage<InputError>(HasSubstr("key 'test_constant.value'")));
  // A sub-map of a backend that is not selected is read but not checked.
  EXPECT_EQ(ReadYaml("type: builtin\ntest_constant: {value: -1}\n").ConfigString(),
            FeatureExtractorOptions().ConfigString());
}

TEST(FeatureOptions, BackendOptionsAreCopiedWithTheirOwner) {
  FeatureExtractorOptions a;
  EXPECT_EQ(a.Find("builtin"), nullptr);
  EXPECT_EQ(std::as_const(a).Backend<BuiltinFeatureOptions>().channels, 256);  // Defaults, nothing stored.
  EXPECT_EQ(a.Find("builtin"), nullptr);
  a.Backend<BuiltinFeatureOptions>().channels = 8;
  FeatureExtractorOptions b = a;
  b.Backend<BuiltinFeatureOptions>().channels = 9;
  EXPECT_EQ(a.Backend<BuiltinFeatureOptions>().channels, 8);
  EXPECT_EQ(b.Backend<BuiltinFeatureOptions>().channels, 9);
  a = b;
  EXPECT_EQ(a.Backend<BuiltinFeatureOptions>().channels, 9);
  EXPECT_THAT(a.ConfigString(), HasSubstr("C=9;"));
  EXPECT_EQ(&a.Backend("builtin"), &a.Backend<BuiltinFeatureOptions>());
  EXPECT_THROW(a.Backend("nope"), InputError);
}

TEST(FeatureCapabilities, OnlyNpzReadsItsTensors) {
  TempDir tmp;
  DenseTensor t(2, 3, 4);
  WriteSeq2SingleTensor(tmp.path() / "0000000.npz", t.View());
  FeatureExtractorOptions npz = OfType("npz");
  npz.Backend<NpzFeatureOptions>().folder = tmp.path().string();
  const auto ex = FeatureExtractor::Create(npz);
  const PrecomputedTensors* pre = ex->Capabilities().precomputed;
  ASSERT_NE(pre, nullptr);
  EXPECT_EQ(pre->NumFrames(), 1);
  EXPECT_EQ(pre->Load(0).channels, 4);
  EXPECT_EQ(FeatureExtractor::Create(FeatureExtractorOptions())->Capabilities().precomputed, nullptr);
}

// Registering a taken name is a bug (two backends would answer to one name).
TEST(FeatureRegistryDeathTest, RegisteringANameTwiceAborts) {
  FeatureExtractorBackends();
  EXPECT_DEATH(RegisterFeatureExtractor<BuiltinFeatureOptions>(), "feature extractor backend 'builtin' registered twice");
}

}  // namespace
}  // namespace janus
