// The retrieval stages (experiments/stages.h) directly: each builds its artefact once per key,
// the key is the one its *StageKey function names, and a second call reads the cache.
#include "experiments/stages.h"

#include <gtest/gtest.h>

#include <iterator>
#include <random>

#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;

// `frames` random 3 x 4 x 8 tensors (seeded), and the views of them.
struct Tensors {
  std::vector<std::vector<float>> data;
  std::vector<TensorView> views;
};
Tensors RandomTensors(int frames, unsigned seed) {
  Tensors t;
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  t.data.resize(frames);
  for (auto& d : t.data) {
    d.resize(3 * 4 * 8);
    for (float& x : d) x = normal(rng);
  }
  for (const auto& d : t.data) t.views.push_back({d.data(), 3, 4, 8, 16});
  return t;
}

// The stage's cache entries.
long Entries(const fs::path& dir) { return std::distance(fs::directory_iterator(dir), fs::directory_iterator()); }

TEST(Stages, VladIsKeyedByTheStoreFolderAndItsOptionsAndReadBackFromTheCache) {
  TempDir tmp;
  StageCache cache(tmp.path() / "stages");
  const fs::path store = tmp.path() / "features" / "reference_rear";
  VladOptions options;
  options.num_clusters = 4;
  const Tensors first = RandomTensors(12, 1), other = RandomTensors(12, 2);
  std::string key;
  const Vlad trained = VladStage(cache, store, first.views, options, &key);
  EXPECT_EQ(key, VladStageKey(store, options));
  EXPECT_EQ(Entries(tmp.path() / "stages" / "vlad"), 1);
  // The same store folder is the same codebook: the cache's, not one trained on what is
  // passed now (a store folder never changes its tensors).
  std::string again;
  const Vlad cached = VladStage(cache, store, other.views, options, &again);
  EXPECT_EQ(again, key);
  EXPECT_EQ(Entries(tmp.path() / "stages" / "vlad"), 1);
  EXPECT_EQ(EncodeAll(cached, first.views).rows, EncodeAll(trained, first.views).rows);
  EXPECT_NE(EncodeAll(Vlad::Train(other.views, options), first.views).rows, EncodeAll(trained, first.views).rows);
  // Other options or another store: another entry and key.
  VladOptions three = options;
  three.num_clusters = 3;
  std::string key3, key_other;
  VladStage(cache, store, first.views, three, &key3);
  VladStage(cache, tmp.path() / "features" / "query_front", other.views, options, &key_other);
  EXPECT_NE(key3, key);
  EXPECT_NE(key_other, key);
  EXPECT_EQ(Entries(tmp.path() / "stages" / "vlad"), 3);
}

TEST(Stages, GlobalDescriptorsAreEncodedOncePerStoreRetrievalAndOrientation) {
  TempDir tmp;
  StageCache cache(tmp.path() / "stages");
  const fs::path store = tmp.path() / "features" / "query_front";
  int encoded = 0;
  auto encode = [&] {  // Each build's first value is its number (the rows are normalised on reading).
    ++encoded;
    GlobalDescriptors g;
    g.rows = DescriptorMatrix::Constant(5, 6, 1.0f);
    g.rows.col(0).setConstant(static_cast<float>(encoded));
    return g;
  };
  const GlobalDescriptors a = GlobalStage(cache, store, "vlad;k", false, encode);
  const GlobalDescriptors b = GlobalStage(cache, store, "vlad;k", false, encode);
  EXPECT_EQ(encoded, 1);
  EXPECT_EQ(b.rows, a.rows);
  EXPECT_TRUE(cache.Has("global", GlobalStageKey(store, "vlad;k", false)));
  // Exchanged halves, another retrieval and another store are other artefacts.
  const GlobalDescriptors exchanged = GlobalStage(cache, store, "vlad;k", true, encode);
  EXPECT_EQ(encoded, 2);
  EXPECT_NE(exchanged.rows, a.rows);
  GlobalStage(cache, store, "learned;m", false, encode);
  GlobalStage(cache, tmp.path() / "features" / "other", "vlad;k", false, encode);
  EXPECT_EQ(encoded, 4);
  EXPECT_EQ(GlobalStage(cache, store, "vlad;k", true, encode).rows, exchanged.rows);
  EXPECT_EQ(encoded, 4);
}

}  // namespace
}  // namespace janus::experiments
