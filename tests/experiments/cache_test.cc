// The stage cache of the sweep runner (experiments/cache.h), directly: one entry per
// (stage, key), built once, atomically, never partial; its arrays read back exactly and a
// hostile array header (a cache can arrive inside a downloaded dataset) is an InputError.
#include "experiments/cache.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "core/error.h"
#include "core/io.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;
using ::testing::HasSubstr;

int Entries(const fs::path& dir) {
  int n = 0;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  return n;
}

TEST(StageCache, BuildsOncePerKeyAndKeepsTheKey) {
  TempDir tmp;
  StageCache cache(tmp.path() / "stages");
  int builds = 0;
  auto build = [&](const fs::path& dir) {
    ++builds;
    WriteFileAtomic(dir / "out.txt", "artefact " + std::to_string(builds));
  };
  const fs::path a = cache.GetOrBuild("features", "key A", build);
  EXPECT_EQ(builds, 1);
  EXPECT_TRUE(cache.Has("features", "key A"));
  EXPECT_EQ(ReadFile(a / "key.txt"), "key A");
  EXPECT_EQ(ReadFile(a / "out.txt"), "artefact 1");
  EXPECT_EQ(a, cache.Entry("features", "key A"));
  EXPECT_EQ(a.parent_path(), tmp.path() / "stages" / "features");
  EXPECT_EQ(a.filename().string(), ContentHash("key A"));
  EXPECT_EQ(ContentHash("key A").size(), 16u);

  // Same key: the same folder, not rebuilt. Another key or another stage: a new entry.
  EXPECT_EQ(cache.GetOrBuild("features", "key A", build), a);
  EXPECT_EQ(builds, 1);
  const fs::path b = cache.GetOrBuild("features", "key B", build);
  const fs::path c = cache.GetOrBuild("global", "key A", build);
  EXPECT_EQ(builds, 3);
  EXPECT_NE(b, a);
  EXPECT_NE(c, a);
  EXPECT_EQ(ReadFile(b / "out.txt"), "artefact 2");
  // A second cache object on the same root sees the entries (a resumed run).
  StageCache again(tmp.path() / "stages");
  EXPECT_TRUE(again.Has("features", "key B"));
  EXPECT_FALSE(again.Has("features", "key C"));
}

TEST(StageCache, AFailedBuildLeavesNoEntryAndNoTemporary) {
  TempDir tmp;
  StageCache cache(tmp.path());
  EXPECT_THROW(cache.GetOrBuild("distances", "k",
                                [](const fs::path& dir) {
                                  WriteFileAtomic(dir / "half.bin", "half of it");
                                  throw InputError("a frame is missing");
                                }),
               InputError);
  EXPECT_FALSE(cache.Has("distances", "k"));
  EXPECT_EQ(Entries(tmp.path() / "distances"), 0);  // Neither the entry nor its temporary.
  int builds = 0;
  cache.GetOrBuild("distances", "k", [&](const fs::path&) { ++builds; });
  EXPECT_EQ(builds, 1);
  EXPECT_EQ(Entries(tmp.path() / "distances"), 1);
}

TEST(StageCache, AnEntryWithAnotherKeyIsAFailureNotAHit) {
  TempDir tmp;
  StageCache cache(tmp.path());
  const fs::path e = cache.GetOrBuild("vlad", "the key", [](const fs::path&) {});
  WriteFileAtomic(e / "key.txt", "another key");
  try {
    cache.GetOrBuild("vlad", "the key", [](const fs::path&) { FAIL() << "rebuilt"; });
    FAIL() << "a colliding entry was used";
  } catch (const Failure& f) {
    EXPECT_THAT(f.what(), HasSubstr("cache key collision"));
  }
}

TEST(StageCacheArrays, RoundTripExactly) {
  TempDir tmp;
  const std::vector<float> f = {0.f, -1.5f, 3.25e-8f, 1e30f, 7.f, 8.f};
  WriteFloatArray(tmp.path() / "f.bin", {2, 3}, f);
  std::vector<size_t> shape;
  EXPECT_EQ(ReadFloatArray(tmp.path() / "f.bin", &shape), f);
  EXPECT_EQ(shape, (std::vector<size_t>{2, 3}));
  const std::vector<int> i = {-7, 0, 2147483647};
  WriteIntArray(tmp.path() / "i.bin", {3}, i);
  EXPECT_EQ(ReadIntArray(tmp.path() / "i.bin", &shape), i);
  EXPECT_EQ(shape, (std::vector<size_t>{3}));
  WriteIntArray(tmp.path() / "empty.bin", {0, 4}, {});
  EXPECT_TRUE(ReadIntArray(tmp.path() / "empty.bin", &shape).empty());
  EXPECT_EQ(shape, (std::vector<size_t>{0, 4}));
}

TEST(StageCacheArrays, HostileHeadersAreInputErrors) {
  TempDir tmp;
  const fs::path p = tmp.path() / "a.bin";
  const std::string eight_bytes(8, '\0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no header line", "janus-array float32 1 2"},
      {"another dtype", "janus-array int32 1 2\n" + eight_bytes},
      {"not an array", "PK\x03\x04 1 2\n" + eight_bytes},
      {"missing dims", "janus-array float32\n" + eight_bytes},
      {"too many dims", "janus-array float32 9 1 1 1 1 1 1 1 1 2\n" + eight_bytes},
      {"huge dims", "janus-array float32 4000000000000000000\n" + eight_bytes},
      {"negative extent", "janus-array float32 2 -1 -2\n" + eight_bytes},
      {"missing extent", "janus-array float32 2 2\n" + eight_bytes},
      {"extent not a number", "janus-array float32 1 two\n" + eight_bytes},
      {"trailing junk", "janus-array float32 1 2 x\n" + eight_bytes},
      // 2^62 x 4 x 4 bytes wraps to 0 in 64 bits: the product must not.
      {"product overflows", "janus-array float32 3 4611686018427387904 4 0\n"},
      {"overflow to the data size", "janus-array float32 2 4611686018427387906 1\n" + eight_bytes},
      {"truncated", "janus-array float32 1 3\n" + eight_bytes},
      {"too long", "janus-array float32 1 1\n" + eight_bytes},
  };
  for (const auto& [what, bytes] : cases) {
    WriteFileAtomic(p, bytes);
    std::vector<size_t> shape;
    try {
      ReadFloatArray(p, &shape);
      ADD_FAILURE() << what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(p.string())) << what;
    }
  }
}

}  // namespace
}  // namespace janus::experiments
