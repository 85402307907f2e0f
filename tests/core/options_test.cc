#include "core/options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace janus {
namespace {

using ::testing::HasSubstr;

// An options struct in the project's shape, to exercise the loader.
struct ExampleOptions {
  double depth_threshold_m = 50;  // Keep keypoints closer than this, metres.
  int seq_len = 12;               // Reference frames per sequence.
  std::string name = "x";         // Free text.
  std::vector<int> skips = {1};   // Frame skips.
  void Check() const {
    JANUS_CHECK_OPTION(ExampleOptions, depth_threshold_m, depth_threshold_m > 0);
    JANUS_CHECK_OPTION(ExampleOptions, seq_len, seq_len >= 1);
  }
};

ExampleOptions Load(const std::string& yaml) {
  YamlMap map(LoadYamlString(yaml, "example.yaml"), "example.yaml");
  ExampleOptions o;
  map.Get("depth_threshold_m", &o.depth_threshold_m);
  map.Get("seq_len", &o.seq_len);
  map.Get("name", &o.name);
  map.Get("skips", &o.skips);
  map.Finish();
  CheckAt(map, [&] { o.Check(); });
  return o;
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Load(yaml);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Options, ReadsValues) {
  const ExampleOptions o = Load("depth_threshold_m: 10.5\nseq_len: 4\nname: hi\nskips: [1, 2, 4]\n");
  EXPECT_EQ(o.depth_threshold_m, 10.5);
  EXPECT_EQ(o.seq_len, 4);
  EXPECT_EQ(o.name, "hi");
  EXPECT_EQ(o.skips, (std::vector<int>{1, 2, 4}));
}

TEST(Options, UnknownKeySuggestsTheClosest) {
  EXPECT_EQ(ErrorOf("seq_len: 3\ndepth_treshold_m: 5\n"),
            "example.yaml:2: key 'depth_treshold_m': unknown key (did you mean "
            "'depth_threshold_m'?)");
}

TEST(Options, WrongTypeNamesLineKeyAndValue) {
  EXPECT_EQ(ErrorOf("name: a\n\nseq_len: twelve\n"),
            "example.yaml:3: key 'seq_len': expected an integer, got 'twelve'");
  EXPECT_EQ(ErrorOf("seq_len: 2.5\n"), "example.yaml:1: key 'seq_len': expected an integer, got '2.5'");
  EXPECT_THAT(ErrorOf("skips: 3\n"), HasSubstr("expected a list"));
}

TEST(Options, OutOfRangeNamesTheConstraint) {
  EXPECT_EQ(ErrorOf("seq_len: 3\ndepth_threshold_m: -3\n"),
            "example.yaml:2: key 'depth_threshold_m': ExampleOptions::depth_threshold_m = -3. "
            "Violated constraint: depth_threshold_m > 0");
}

TEST(Options, MalformedYamlNamesLineAndColumn) {
  EXPECT_THAT(ErrorOf("seq_len: [1, 2\nname: x\n"), HasSubstr("example.yaml:"));
  EXPECT_THAT(ErrorOf("seq_len: [1, 2\nname: x\n"), HasSubstr("malformed YAML"));
}

TEST(Options, DidYouMeanOnlyWhenClose) {
  EXPECT_EQ(DidYouMean("sed_len", {"seq_len", "name"}), "seq_len");
  EXPECT_EQ(DidYouMean("completely_different", {"seq_len", "name"}), "");
}

}  // namespace
}  // namespace janus
