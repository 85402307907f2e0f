#include "core/progress.h"

#include <gtest/gtest.h>

namespace janus {
namespace {

TEST(Progress, FormatShowsDoneTotalRateAndEta) {
  // 25 of 100 in 10 s: 2.5/s, 75 left -> 30 s.
  EXPECT_EQ(Progress::Format("render", 25, 100, 10.0),
            "render: 25/100 (25%) 2.50/s ETA 0:30 elapsed 10.0s");
  EXPECT_EQ(Progress::Format("x", 0, 10, 0.0), "x: 0/10 (0%) 0.00/s ETA -- elapsed 0.0s");
}

TEST(Progress, CountsTicksFromThreads) {
  Progress p("count", 1000, 1e9);
  #pragma omp parallel for
  for (int i = 0; i < 1000; ++i) p.Tick();
  EXPECT_EQ(p.done(), 1000);
}

}  // namespace
}  // namespace janus
