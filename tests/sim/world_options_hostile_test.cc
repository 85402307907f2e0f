// World YAMLs a hostile user writes: each is an InputError at
// the key, before anything is generated.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/world_options.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& yaml) {
  return testing_util::InputErrorOf([&] { LoadWorldSpecFromString(yaml, "w.yaml"); });
}

TEST(WorldOptionsHostile, TraverseNamesThatEscapeTheOutputAreRefused) {
  for (const char* bad : {"..", ".", "../up", "/abs", "a/b", "x`id`", ".hidden"})
    EXPECT_THAT(ErrorOf(std::string("traverses:\n  - name: \"") + bad + "\"\n"),
                HasSubstr("w.yaml:2: key 'traverses[0].name'"))
        << bad;
  EXPECT_EQ(ErrorOf("traverses:\n  - name: q_night-2\n"), "");
}

TEST(WorldOptionsHostile, NonFiniteAndAbsurdNumbersStopAtTheKey) {
  EXPECT_THAT(ErrorOf("route:\n  min_curve_radius_m: .inf\n"),
              HasSubstr("w.yaml:2: key 'route.min_curve_radius_m': expected a finite number"));
  EXPECT_THAT(ErrorOf("traverses:\n  - name: a\n    gps_noise_m: .inf\n"),
              HasSubstr("key 'traverses[0].gps_noise_m': expected a finite number"));
  EXPECT_THAT(ErrorOf("traverses:\n  - name: a\n    speed_mps: 1e-308\n"),
              HasSubstr("key 'traverses[0].speed_mps'"));
  EXPECT_THAT(ErrorOf("traverses:\n  - name: a\n    gps_noise_m: 1e300\n"),
              HasSubstr("key 'traverses[0].gps_noise_m'"));
}

TEST(WorldOptionsHostile, IntegersDoNotWrap) {
  // 4294967456 = 2^32 + 160 was read as 160.
  EXPECT_THAT(ErrorOf("rig:\n  width: 4294967456\n"),
              HasSubstr("w.yaml:2: key 'rig.width': integer '4294967456' is out of range"));
}

TEST(WorldOptionsHostile, DuplicateKeysAreAnError) {
  EXPECT_THAT(ErrorOf("seed: 1\nseed: 2\n"), HasSubstr("w.yaml:2: key 'seed' appears twice"));
}

}  // namespace
}  // namespace janus::sim
