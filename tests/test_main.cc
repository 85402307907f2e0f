// Shared gtest main: every test starts from the same global seed.
#include <gtest/gtest.h>

#include "core/logging.h"
#include "core/rng.h"

namespace {
class ReseedListener : public testing::EmptyTestEventListener {
  void OnTestStart(const testing::TestInfo&) override { janus::SetGlobalSeed(42); }
};
}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  janus::InitLogging(janus::Verbosity::kQuiet);
  testing::UnitTest::GetInstance()->listeners().Append(new ReseedListener);
  return RUN_ALL_TESTS();
}
