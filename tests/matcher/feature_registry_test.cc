// Feature backend options: ConfigString pinned per backend (it is hashed into feature-store,
// stage-cache and sweep-unit keys, so a change would silently orphan or mix cached results)
// and the YAML round trip Emit -> Read.
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "matcher/feature_extractor.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::TempDir;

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
  // The committed model's weights: retraining models/janus-features-v1 changes this on purpose.
  EXPECT_EQ(OfType("learned").ConfigString(),
            "learned;model=models/janus-features-v1.yaml;weights=2935699:94a845ae57e07b94");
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
            "learned;model=" + (tmp.path() / "m.yaml").string() + ";weights=123:abc");
  EXPECT_EQ(ReadYaml("type: learned\nlearned: {model: /nonexistent/m.yaml}").ConfigString(),
            "learned;model=/nonexistent/m.yaml;weights=unreadable");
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

}  // namespace
}  // namespace janus
