// Sweep YAMLs a hostile user writes: each is an InputError
// naming file:line and key, in well under a second.
#include <chrono>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include "core/dataset.h"
#include "core/error.h"
#include "experiments/runner.h"
#include "experiments/sweep_spec.h"
#include "matcher/feature_extractor.h"
#include "matcher/feature_store.h"
#include "matcher/seq2single.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;
using ::testing::HasSubstr;

const char kHead[] =
    "dataset: /nonexistent\nqueries: [{traverse: q, camera: front}]\n";

std::string ErrorOf(const std::string& yaml) {
  TempDir tmp;
  std::ofstream(tmp.path() / "s.yaml") << yaml;
  try {
    LoadSweepSpec(tmp.path() / "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepHostile, TheBaseSpecLoads) { EXPECT_EQ(ErrorOf(std::string("name: x\n") + kHead), ""); }

// A sweep names either the dataset it runs on or the world it generates (world_sweep_test).
TEST(SweepHostile, ADatasetOrAWorldIsRequiredAndNotBoth) {
  const std::string queries = "queries: [{traverse: q, camera: front}]\n";
  EXPECT_EQ(ErrorOf("name: x\nworld: scenes/tiny.yaml\n" + queries), "");
  EXPECT_THAT(ErrorOf("name: x\nworld: scenes/tiny.yaml\ndataset: d\n" + queries),
              HasSubstr("s.yaml:2: key 'world': give either 'dataset' (an existing dataset) or 'world'"));
  EXPECT_THAT(ErrorOf("name: x\nworld: ''\n" + queries),
              HasSubstr("s.yaml:2: key 'world': must name a world YAML"));
  EXPECT_THAT(ErrorOf("name: x\n" + queries), HasSubstr("'dataset'"));
  EXPECT_THAT(ErrorOf("name: x\ndataset: ''\n" + queries),
              HasSubstr("s.yaml:2: key 'dataset': must name an existing dataset folder"));
}

TEST(SweepHostile, NamesThatBecomeTitlesOrPathsAreSafe) {
  // A depth-source name reached gnuplot's backquote substitution; a sweep name moved the
  // output folder.
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead +
                      "depth_sources:\n  - {name: \"gt`touch /tmp/x`\", type: gt}\n"),
              HasSubstr("key 'depth_sources'"));
  EXPECT_THAT(ErrorOf(std::string("name: ../../escape\n") + kHead),
              HasSubstr("s.yaml:1: key 'name': SweepSpec::name = ../../escape. Violated "
                        "constraint: 1-128 characters"));
  EXPECT_THAT(ErrorOf("name: x\ndataset: /d\nqueries: [{traverse: ../q, camera: front}]\n"),
              HasSubstr("key 'queries'"));
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "reference: {traverse: r, camera: /etc}\n"),
              HasSubstr("key 'reference'"));
}

TEST(SweepHostile, InfinityStopsAtTheKey) {
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "radius_m: .inf\n"),
              HasSubstr("s.yaml:4: key 'radius_m': expected a finite number, got '.inf'"));
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "radii_m: [0, .inf]\n"),
              HasSubstr("expected a finite number"));
}

TEST(SweepHostile, WhatASweepMayAskForIsBounded) {
  std::string radii = "radii_m: [0";
  for (int i = 1; i < 100000; ++i) radii += ", " + std::to_string(i % 60);
  radii += "]\n";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + radii),
              HasSubstr("SweepSpec::radii_m = 100000 values. Violated constraint: at most 1000"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "seq_len: [2147483647]\n"),
              HasSubstr("Violated constraint: seq_len <= 10000"));
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "frame_skip: [2147483647]\n"),
              HasSubstr("Violated constraint: frame_skip <= 10000"));
  EXPECT_THAT(ErrorOf(std::string("name: x\n") + kHead + "seq_len: [4294967297]\n"),
              HasSubstr("out of range"));
}

TEST(SweepHostile, Seq2SingleOptionsBoundTheSkipSoOffsetsFitInt) {
  Seq2SingleOptions o;
  o.frame_skip = 2147483647;
  EXPECT_THROW(o.Check(), InputError);
  o.frame_skip = kMaxFrameSkip;
  o.seq_len = kMaxSeqLen;
  EXPECT_NO_THROW(o.Check());
  const auto offsets = SequenceOffsets(kMaxSeqLen, kMaxFrameSkip);
  EXPECT_EQ(offsets.front(), -(kMaxSeqLen / 2) * kMaxFrameSkip);
}

// A sweep YAML's `output:` follows the rule of names in a dataset: it may not climb with
// '..' (it moved the output like `name: ../x` did), and it is a folder or absent.
TEST(SweepHostile, OutputFromTheYamlMayNotClimbOrBeAFile) {
  const std::string base = std::string("name: x\n") + kHead;
  EXPECT_EQ(ErrorOf(base + "output: out/sweeps/x\n"), "");
  EXPECT_EQ(ErrorOf(base + "output: /tmp/janus-sweeps/x\n"), "");
  EXPECT_THAT(ErrorOf(base + "output: ../escape\n"),
              HasSubstr("s.yaml:4: key 'output': output folder '../escape' climbs with '..'. "
                        "Violated constraint: a path without '..' components"));
  EXPECT_THAT(ErrorOf(base + "output: out/../../escape\n"), HasSubstr("climbs with '..'"));
  EXPECT_THAT(ErrorOf(base + "output: /tmp/a/../../etc\n"), HasSubstr("climbs with '..'"));
  EXPECT_THAT(ErrorOf(base + "output: \"\"\n"),
              HasSubstr("key 'output': output folder is empty"));
  TempDir tmp;
  std::ofstream(tmp.path() / "file") << "x";
  ASSERT_EQ(mkfifo((tmp.path() / "fifo").c_str(), 0600), 0);
  EXPECT_THAT(ErrorOf(base + "output: " + (tmp.path() / "file").string() + "\n"),
              HasSubstr("key 'output': output folder '" + (tmp.path() / "file").string() +
                        "' is a file. Violated constraint: a folder (or absent)"));
  EXPECT_THAT(ErrorOf(base + "output: " + (tmp.path() / "fifo").string() + "\n"),
              HasSubstr("is a FIFO. Violated constraint: a folder (or absent)"));
}

// What a sweep writes inside its output stays there: units/ (or results.csv, figures/...)
// symlinked out of the output folder is refused, by RunSweep before anything is opened,
// as cache/features symlinked out of a dataset is.
TEST(SweepHostile, WhatASweepWritesStaysInItsOutput) {
  TempDir tmp;
  std::ofstream(tmp.path() / "s.yaml")
      << "name: x\n" << kHead << "output: " << (tmp.path() / "out").string() << "\n";
  SweepSpec spec = LoadSweepSpec(tmp.path() / "s.yaml");
  EXPECT_NO_THROW(CheckSweepOutput(spec));
  fs::create_directories(tmp.path() / "out" / "inside");
  fs::create_directories(tmp.path() / "elsewhere");
  fs::create_directory_symlink(tmp.path() / "out" / "inside", tmp.path() / "out" / "figures");
  EXPECT_NO_THROW(CheckSweepOutput(spec));  // a symlink that stays inside is fine
  fs::create_directory_symlink(tmp.path() / "elsewhere", tmp.path() / "out" / "units");
  try {
    RunSweep(spec, RunOptions{});
    ADD_FAILURE() << "RunSweep wrote through a symlink out of its output";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sweep 'x' (" + (tmp.path() / "s.yaml").string() +
                                    "): units of the output folder resolves to " +
                                    fs::canonical(tmp.path() / "elsewhere").string()));
    EXPECT_THAT(e.what(), HasSubstr("Violated constraint: stays under its root"));
  }
  fs::remove(tmp.path() / "out" / "units");
  std::ofstream(tmp.path() / "elsewhere" / "r.csv") << "";
  fs::create_symlink(tmp.path() / "elsewhere" / "r.csv", tmp.path() / "out" / "results.csv");
  EXPECT_THROW(CheckSweepOutput(spec), InputError);
  EXPECT_TRUE(fs::is_empty(tmp.path() / "elsewhere" / "r.csv"));
}

// A method that needs label maps (lostx) on a dataset without them is refused before any
// feature is extracted, naming the missing folder and the matchers that need none.
TEST(SweepHostile, AMethodThatNeedsLabelsIsRefusedBeforeAnyFeatureIsExtracted) {
  TempDir tmp;
  const fs::path data = tmp.path() / "data";
  testing_util::WriteDatasetHeader(data, "t0", 2, "tiny", "overcast_summer", {"front", "rear"});
  for (const char* camera : {"front", "rear"}) fs::create_directories(data / "t0" / camera / "depth");
  std::ofstream(tmp.path() / "s.yaml") << "name: x\ndataset: " << data.string()
                                       << "\nreference: {traverse: t0, camera: rear}\n"
                                          "queries: [{traverse: t0, camera: front}]\nmethods: [lostx]\noutput: "
                                       << (tmp.path() / "out").string() << "\n";
  try {
    RunSweep(LoadSweepSpec(tmp.path() / "s.yaml"), RunOptions{});
    ADD_FAILURE() << "lostx ran on a dataset without label maps";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr((data / "t0" / "rear" / "labels").string() +
                                    ": place matcher 'lostx' needs label maps"));
    EXPECT_THAT(e.what(), HasSubstr("matchers that need no labels: "));
  }
  EXPECT_FALSE(fs::exists(data / "cache" / "features"));
}

// --store (or the default <dataset>/cache/features) is the root of the feature store: a
// dataset, traverse or camera folder symlinked out of it is refused.
TEST(SweepHostile, FeatureStoreFoldersStayInTheirStore) {
  TempDir tmp;
  const fs::path data = tmp.path() / "data";
  testing_util::WriteDatasetHeader(data, "t0", 1, "tiny", "overcast_summer");
  const Dataset ds = Dataset::Open(data);
  const auto extractor = FeatureExtractor::Create(FeatureExtractorOptions{});
  const fs::path store = tmp.path() / "store";
  const fs::path folder = FeatureStoreFolder(store, ds, "t0", "front", *extractor);
  ASSERT_EQ(folder.parent_path().parent_path().parent_path().parent_path(), store);
  const fs::path dset = folder.parent_path().parent_path().parent_path();
  fs::create_directories(dset / "t0");
  fs::create_directories(tmp.path() / "elsewhere");
  fs::create_directory_symlink(tmp.path() / "elsewhere", dset / "t0" / "front");
  try {
    FeatureStoreFolder(store, ds, "t0", "front", *extractor);
    ADD_FAILURE() << "a camera folder symlinked out of the store was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the feature store folder resolves to " +
                                    fs::canonical(tmp.path() / "elsewhere").string()));
  }
  // The default store: cache/features symlinked out of the dataset is refused.
  fs::create_directories(data / "cache");
  fs::create_directory_symlink(tmp.path() / "elsewhere", data / "cache" / "features");
  EXPECT_THROW(DefaultFeatureStoreRoot(ds), InputError);
}

}  // namespace
}  // namespace janus::experiments
