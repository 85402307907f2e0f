#include "core/options.h"
#include "tests/test_util.h"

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
  JANUS_YAML_FIELDS(depth_threshold_m, seq_len, name, skips)
};

ExampleOptions Load(const std::string& yaml) {
  YamlMap map(LoadYamlString(yaml, "example.yaml"), "example.yaml");
  ExampleOptions o;
  GetYamlFields(&map, &o);
  map.Finish();
  CheckAt(map, [&] { o.Check(); });
  return o;
}

std::string ErrorOf(const std::string& yaml) {
  return testing_util::InputErrorOf([&] { Load(yaml); });
}

TEST(Options, ReadsValues) {
  const ExampleOptions o = Load("depth_threshold_m: 10.5\nseq_len: 4\nname: hi\nskips: [1, 2, 4]\n");
  EXPECT_EQ(o.depth_threshold_m, 10.5);
  EXPECT_EQ(o.seq_len, 4);
  EXPECT_EQ(o.name, "hi");
  EXPECT_EQ(o.skips, (std::vector<int>{1, 2, 4}));
}

// JANUS_YAML_FIELDS lists each field once, under its own name: EmitYamlFields writes them in
// that order, GetYamlFields reads them back, RequireYamlFields names the first one missing.
TEST(Options, YamlFieldsAreWrittenReadAndRequiredByTheirNames) {
  ExampleOptions o;
  o.depth_threshold_m = 7.25;
  o.seq_len = 3;
  o.name = "two words";
  o.skips = {2, 5};
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitYamlFields(e, o);
  e << YAML::EndMap;
  EXPECT_EQ(std::string(e.c_str()),
            "depth_threshold_m: 7.25\nseq_len: 3\nname: two words\nskips:\n  - 2\n  - 5");
  const ExampleOptions back = Load(e.c_str());
  EXPECT_EQ(back.depth_threshold_m, 7.25);
  EXPECT_EQ(back.seq_len, 3);
  EXPECT_EQ(back.name, "two words");
  EXPECT_EQ(back.skips, (std::vector<int>{2, 5}));
  // Absent keys keep their values when optional...
  EXPECT_EQ(Load("seq_len: 9\n").depth_threshold_m, 50);
  // ... and are named, with the file and line, when required.
  YamlMap map(LoadYamlString("depth_threshold_m: 1\nseq_len: 2\nskips: [1]\n", "req.yaml"), "req.yaml");
  ExampleOptions r;
  EXPECT_EQ(testing_util::InputErrorOf([&] { RequireYamlFields(&map, &r); }),
            "req.yaml:1: key 'name': required key is missing");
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

// Integers that do not fit the field are an error, not wrapped.
TEST(Options, IntegerOutOfRangeOfTheFieldIsAnError) {
  EXPECT_EQ(ErrorOf("seq_len: 4294967456\n"),
            "example.yaml:1: key 'seq_len': integer '4294967456' is out of range (-2147483648 "
            "to 2147483647)");
  EXPECT_THAT(ErrorOf("skips: [1, 2147483648]\n"), HasSubstr("out of range"));
  EXPECT_THAT(ErrorOf("seq_len: 99999999999999999999999\n"), HasSubstr("expected an integer"));
  YamlMap map(LoadYamlString("w: 70000\nu: -1\n", "u.yaml"), "u.yaml");
  uint16_t w = 0;
  unsigned u = 0;
  EXPECT_THROW(map.Get("w", &w), InputError);
  EXPECT_THROW(map.Get("u", &u), InputError);
}

// A duplicate key is an error naming its line (yaml-cpp keeps the first).
TEST(Options, DuplicateKeyIsAnError) {
  EXPECT_EQ(ErrorOf("seq_len: 3\nname: a\nseq_len: 5\n"),
            "example.yaml:3: key 'seq_len' appears twice in one mapping. Violated constraint: "
            "unique keys");
  EXPECT_THROW(LoadYamlString("a:\n  - {x: 1, x: 2}\n", "n.yaml"), InputError);
  EXPECT_NO_THROW(LoadYamlString("a: {x: 1}\nb: {x: 2}\n", "ok.yaml"));
}

// .inf / .nan / overflowing numbers stop at the key (they reached
// internal CHECKs: sim/scene.cc, analysis/metrics.cc).
TEST(Options, NonFiniteNumbersAreRefusedAtTheKey) {
  EXPECT_EQ(ErrorOf("depth_threshold_m: .inf\n"),
            "example.yaml:1: key 'depth_threshold_m': expected a finite number, got '.inf'");
  EXPECT_THAT(ErrorOf("depth_threshold_m: .nan\n"), HasSubstr("expected a finite number"));
  EXPECT_THAT(ErrorOf("depth_threshold_m: -.Inf\n"), HasSubstr("expected a finite number"));
  EXPECT_THAT(ErrorOf("depth_threshold_m: 1e999\n"), HasSubstr("depth_threshold_m"));
  YamlMap map(LoadYamlString("r: [1, .inf]\n", "l.yaml"), "l.yaml");
  std::vector<double> r;
  EXPECT_THROW(map.Get("r", &r), InputError);
}

}  // namespace
}  // namespace janus
