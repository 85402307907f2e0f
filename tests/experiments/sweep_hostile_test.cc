// Sweep YAMLs a hostile user writes (issue 13 items 1, 3, 4, 5, 7): each is an InputError
// naming file:line and key, in well under a second.
#include <chrono>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "experiments/sweep_spec.h"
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
  o.sequence_length = kMaxSequenceLength;
  EXPECT_NO_THROW(o.Check());
  const auto offsets = SequenceOffsets(kMaxSequenceLength, kMaxFrameSkip);
  EXPECT_EQ(offsets.front(), -(kMaxSequenceLength / 2) * kMaxFrameSkip);
}

}  // namespace
}  // namespace janus::experiments
