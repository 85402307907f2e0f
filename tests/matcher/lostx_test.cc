#include "matcher/baselines/lostx.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "matcher/baselines/baselines.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;

TEST(LayoutScore, MirroredLayoutAgreesAndSameSideLayoutDisagrees) {
  const int W = 10;
  const std::vector<float> d = {0.1f, 0.2f, 0.3f, 0.5f};  // w = 0.4, 0.3, 0.2, 0
  const std::vector<float> x_ref = {1, 3, 6, 8};
  // Rear camera seeing the same place: every keypoint at the mirrored column.
  const std::vector<float> mirrored = {8, 6, 3, 1};
  EXPECT_NEAR(LayoutScore(d, x_ref, mirrored, W, true), 0.0, 1e-7);
  // The same columns (a layout that does not mirror): u = w x_ref = (0.4, 0.9, 1.2, 0),
  // v = w (W - 1 - x) = (3.2, 1.8, 0.6, 0).
  const double expected = 1.0 - 3.62 / std::sqrt(2.41 * 13.84);
  EXPECT_NEAR(LayoutScore(d, x_ref, x_ref, W, true), expected, 1e-6);
  EXPECT_GT(expected, 0.35);
  // Without mirroring (same-direction matching) the roles swap.
  EXPECT_NEAR(LayoutScore(d, x_ref, x_ref, W, false), 0.0, 1e-7);
  EXPECT_NEAR(LayoutScore(d, x_ref, mirrored, W, false), expected, 1e-6);
  // The worst channel (largest d) has weight 0: moving it changes nothing.
  std::vector<float> moved = mirrored;
  moved[3] = 9;
  EXPECT_NEAR(LayoutScore(d, x_ref, moved, W, true), 0.0, 1e-7);
  // All distances equal: every weight is 0, no layout evidence -> worst score.
  EXPECT_DOUBLE_EQ(LayoutScore({0.2f, 0.2f}, {1, 2}, {8, 7}, W, true), 1.0);
}

TEST(LostDescriptor, HandComputedTwoClassExample) {
  // 4x4 label map over a 2x2 grid: cell 0 road, cell 1 half road / half building, cells 2
  // and 3 building.
  cv::Mat labels = (cv::Mat_<uint8_t>(4, 4) << 3, 3, 3, 2,  //
                    3, 3, 3, 2,                              //
                    2, 2, 2, 2,                              //
                    2, 2, 2, 2);
  const CellLabels cl = ComputeCellLabels(labels, 2, 2, {3, 2}, "test");
  EXPECT_FLOAT_EQ(cl.fraction[0 * 2 + 0], 1.0f);
  EXPECT_FLOAT_EQ(cl.fraction[1 * 2 + 0], 0.5f);
  EXPECT_FLOAT_EQ(cl.fraction[1 * 2 + 1], 0.5f);
  EXPECT_FLOAT_EQ(cl.fraction[3 * 2 + 1], 1.0f);
  EXPECT_EQ(cl.majority[0], kRoad);
  EXPECT_EQ(cl.majority[1], kBuilding);  // Tie: the lower id.
  DenseTensor t(2, 2, 2);
  const float x[4][2] = {{1, 0}, {3, 2}, {0, 5}, {1, 1}};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 2; ++k) t.At(i / 2, i % 2, k) = x[i][k];
  const std::vector<float> lost = LostDescriptor(t.View(), cl);
  ASSERT_EQ(lost.size(), 4u);
  // Road: mu = (5/3, 2/3), residual sum (4/3, 4/3) -> (1, 1) / sqrt 2.
  EXPECT_NEAR(lost[0], 1 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(lost[1], 1 / std::sqrt(2.0), 1e-6);
  // Building: mu = (1, 2.8), residual sum (2, 4.4).
  EXPECT_NEAR(lost[2], 2 / std::sqrt(23.36), 1e-6);
  EXPECT_NEAR(lost[3], 4.4 / std::sqrt(23.36), 1e-6);
  // A class absent from the frame gives a zero block.
  const std::vector<float> veg = LostDescriptor(t.View(), ComputeCellLabels(labels, 2, 2, {6}, "t"));
  EXPECT_EQ(veg, std::vector<float>(2, 0.f));
}

// A tiny dataset with label maps for two traverses, and hand-built tensors on a 1 x 8 grid
// with C = 4: the query sees channel k at column q[k]; reference frame 0 has the same
// keypoints at the mirrored columns (the same place seen from the opposite direction),
// reference frame 1 the same keypoints at the same columns (a layout that contradicts it).
class LostXMatcherTest : public ::testing::Test {
 protected:
  static constexpr int kCols = 8, kC = 4;
  void SetUp() override {
    DatasetWriter w(tmp_.path());
    DatasetInfo info;
    info.traverses = {"ref", "qry"};
    w.WriteInfo(info);
    for (const std::string t : {"ref", "qry"}) {
      TraverseInfo ti;
      ti.name = t;
      ti.num_frames = t == "ref" ? 3 : 1;
      ti.cameras = {"front"};
      w.WriteTraverse(ti);
      for (int f = 0; f < ti.num_frames; ++f)
        w.WriteLabels(t, "front", f, cv::Mat(2, 2 * kCols, CV_8UC1, cv::Scalar(kRoad)));
    }
    const int q[kC] = {0, 2, 3, 6};
    query_tensors_.push_back(Frame(q, {0, 0, 0, 0}));
    int mirrored[kC], same[kC];
    for (int k = 0; k < kC; ++k) {
      mirrored[k] = kCols - 1 - q[k];
      same[k] = q[k];
    }
    // Distinct per-channel perturbations so that the layout weights differ.
    const std::vector<float> p = {0.5f, 1.5f, 3.0f, 6.0f};
    ref_tensors_.push_back(Frame(mirrored, p));
    ref_tensors_.push_back(Frame(same, p));
    ref_tensors_.push_back(Frame(same, p));
    dataset_ = std::make_unique<Dataset>(Dataset::Open(tmp_.path()));
    Build(&ref_, "ref", ref_tensors_);
    Build(&query_, "qry", query_tensors_);
    retrieval_.top_n = 2;
    retrieval_.candidates = {{1, 0}};  // The contradicting frame is ranked first.
    retrieval_.distances = {{0.1f, 0.2f}};
  }
  // Channel k peaks (value 10) at column col[k]; the peak cell's other channels hold
  // perturbation[k] on channel (k + 1) % C; every other value is 0.1.
  static DenseTensor Frame(const int* col, const std::vector<float>& perturbation) {
    DenseTensor t(1, kCols, kC);
    std::fill(t.data.begin(), t.data.end(), 0.1f);
    for (int k = 0; k < kC; ++k) {
      t.At(0, col[k], k) = 10.0f;
      t.At(0, col[k], (k + 1) % kC) = 0.1f + perturbation[k];
    }
    return t;
  }
  void Build(MatchTraverse* t, const std::string& name, const std::vector<DenseTensor>& tensors) {
    t->name = name;
    for (const auto& x : tensors) t->tensors.push_back(x.View());
    ComputeAllKeypoints(t, 1);
    t->dataset = dataset_.get();
    t->traverse = name;
    t->camera = "front";
  }
  MatchContext Context() const { return MatchContext{&ref_, &query_, &retrieval_}; }

  TempDir tmp_;
  std::unique_ptr<Dataset> dataset_;
  std::vector<DenseTensor> ref_tensors_, query_tensors_;
  MatchTraverse ref_, query_;
  Retrieval retrieval_;
};

TEST_F(LostXMatcherTest, LayoutCheckPicksTheMirroredReference) {
  LostXMatcher lostx{LostXOptions()};
  const auto results = MatchAll(lostx, Context(), 1);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].match, 0);
  EXPECT_NEAR(results[0].scores[1], 0.0, 1e-6);  // Mirrored layout: layout score 0.
  EXPECT_GT(results[0].scores[0], 1e-4);         // Contradicting layout.

  // Without the layout check both references look the same (same descriptors): the tie
  // goes to the retrieval's first candidate, the wrong one.
  LostXOptions o;
  o.layout_check = false;
  LostXMatcher plain(o);
  const auto r2 = MatchAll(plain, Context(), 1);
  EXPECT_EQ(plain.Name(), "lostx_no_layout");
  EXPECT_NEAR(r2[0].scores[0], r2[0].scores[1], 1e-7);
  EXPECT_EQ(r2[0].match, 1);
}

TEST_F(LostXMatcherTest, ScoreIsLayoutTimesLostDistanceOverSemanticallyAgreeingKeypoints) {
  // Label the query's channel-0 keypoint cell (column 0) as building: channel 0 is dropped.
  cv::Mat labels(2, 2 * kCols, CV_8UC1, cv::Scalar(kRoad));
  labels(cv::Rect(0, 0, 2, 2)).setTo(kBuilding);
  DatasetWriter(tmp_.path()).WriteLabels("qry", "front", 0, labels);
  LostXMatcher lostx{LostXOptions()};
  lostx.Prepare(Context());
  const double score = lostx.ScorePair(0, 1);

  std::vector<float> dist(kC);
  KeypointDistances(query_.tensors[0], query_.keypoints[0], ref_.tensors[1], ref_.keypoints[1],
                    dist.data());
  std::vector<float> d, xr, xq;
  for (int k = 1; k < kC; ++k) {
    d.push_back(dist[k]);
    xr.push_back(static_cast<float>(ref_.keypoints[1].Col(k)));
    xq.push_back(static_cast<float>(query_.keypoints[0].Col(k)));
  }
  const std::vector<int> classes = {3, 2, 6};
  const auto lost_r = LostDescriptor(
      ref_.tensors[1], ComputeCellLabels(dataset_->ReadLabels("ref", "front", 1), 1, kCols, classes, "r"));
  const auto lost_q = LostDescriptor(query_.tensors[0], ComputeCellLabels(labels, 1, kCols, classes, "q"));
  const double expected = LayoutScore(d, xr, xq, kCols, true) * CosineDistance(lost_r, lost_q);
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(score, expected, 1e-9);
  // Keeping channel 0 would give a different score: the filter really removed it.
  LostXOptions nofilter;
  nofilter.semantic_filter = false;
  LostXMatcher all(nofilter);
  all.Prepare(Context());
  EXPECT_GT(std::abs(all.ScorePair(0, 1) - score), 1e-6);
}

TEST_F(LostXMatcherTest, MissingLabelsAreAnInputError) {
  fs::remove_all(tmp_.path() / "ref" / "front" / "labels");
  LostXMatcher lostx{LostXOptions()};
  try {
    lostx.Prepare(Context());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (tmp_.path() / "ref" / "front" / "labels").string() +
                  ": LoST-X needs semantic label maps (missing)");
  }
}

TEST_F(LostXMatcherTest, Seq2SingleLayoutUsesTheSequenceMinimumKeypoints) {
  // Single image: mean distance times the layout score of the reference frame itself.
  Seq2SingleLayoutOptions o;
  o.seq2single.seq_len = 1;
  o.seq2single.threads = 1;
  Seq2SingleLayoutMatcher m(o);
  m.Prepare(Context());
  const auto s = m.Score(0, {0, 1});
  std::vector<float> dist(kC);
  for (int r : {0, 1}) {
    KeypointDistances(query_.tensors[0], query_.keypoints[0], ref_.tensors[r], ref_.keypoints[r],
                      dist.data());
    std::vector<float> xr, xq;
    double mean = 0;
    for (int k = 0; k < kC; ++k) {
      xr.push_back(static_cast<float>(ref_.keypoints[r].Col(k)));
      xq.push_back(static_cast<float>(query_.keypoints[0].Col(k)));
      mean += dist[k] / kC;
    }
    EXPECT_NEAR(s[r], mean * LayoutScore(dist, xr, xq, kCols, true), 1e-6) << r;
  }
  EXPECT_NEAR(s[0], 0.0, 1e-6);
  EXPECT_GT(s[1], 1e-4);
  // l = 3 around frame 1 covers frames 0, 1, 2; per channel the minimum distance is tied
  // between them (same descriptors) and the earliest frame, 0, provides the layout: agree.
  o.seq2single.seq_len = 3;
  Seq2SingleLayoutMatcher m3(o);
  m3.Prepare(Context());
  EXPECT_NEAR(m3.Score(0, {1})[0], 0.0, 1e-6);
  // Depth filter: with every reference keypoint at 30 m and d = 20 nothing is kept.
  ref_.keypoint_depth_m.assign(3, std::vector<float>(kC, 30.0f));
  Seq2SingleLayoutMatcher filtered(o);
  filtered.Prepare(Context());
  EXPECT_EQ(filtered.Score(0, {1})[0], std::numeric_limits<double>::infinity());
}

TEST_F(LostXMatcherTest, NetVladTop1AndRegistry) {
  RegisterBaselinePlaceMatchers();
  auto nv = CreatePlaceMatcher("netvlad_top1");
  const auto r = MatchAll(*nv, Context(), 1);
  EXPECT_EQ(r[0].match, 1);  // The retrieval's top-1, whatever the layout.
  EXPECT_DOUBLE_EQ(r[0].scores[0], 0.1f);
  for (const char* name : {"lostx", "lostx_no_layout", "seq2single+layout"})
    EXPECT_EQ(CreatePlaceMatcher(name)->Name(), name);
  EXPECT_THROW(CreatePlaceMatcher("lost-x"), InputError);
}

// Sequence matchers are built per grid cell from typed parameters: the same configuration
// as from their YAML options; the others have no cell factory.
TEST_F(LostXMatcherTest, SequenceMatchersPerGridCell) {
  RegisterBaselinePlaceMatchers();
  for (const char* name : {"seq2single", "seq2single+layout"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(IsSequenceMatcher(name));
    const SequenceCell start{.depth_threshold_m = 35, .seq_len = 6, .frame_skip = 2,
                             .anchor = SequenceAnchor::kStart, .threads = 1};
    const auto cell = CreateSequenceMatcher(name, start);
    EXPECT_EQ(cell->Name(), name);
    YAML::Node node;
    node["depth_threshold_m"] = 35;
    node["seq_len"] = 6;
    node["frame_skip"] = 2;
    node["sequence_anchor"] = "start";
    node["threads"] = 1;
    YamlMap opts(node, "cell.yaml");
    EXPECT_EQ(cell->ConfigString(), CreatePlaceMatcher(name, &opts)->ConfigString());
    SequenceCell longer = start;
    longer.seq_len = 12;
    EXPECT_NE(cell->ConfigString(), CreateSequenceMatcher(name, longer)->ConfigString());
    SequenceCell centred = start;
    centred.anchor = SequenceAnchor::kCentre;
    EXPECT_NE(cell->ConfigString(), CreateSequenceMatcher(name, centred)->ConfigString());
  }
  // seq2single takes the global term of a cell; seq2single+layout has none and refuses it,
  // naming why, rather than lose it.
  SequenceCell global{.seq_len = 6, .global_weight = 2};
  EXPECT_NE(CreateSequenceMatcher("seq2single", global)->ConfigString().find(";g=2"), std::string::npos);
  try {
    CreateSequenceMatcher("seq2single+layout", global);
    FAIL() << "seq2single+layout accepted a global weight";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seq2single+layout has no global term"), std::string::npos) << e.what();
  }
  for (const char* name : {"vlad_top1", "netvlad_top1", "lostx", "lostx_no_layout"}) {
    EXPECT_FALSE(IsSequenceMatcher(name)) << name;
    EXPECT_THROW(CreateSequenceMatcher(name, {}), InputError) << name;
  }
}

// The VLAD top-1 baseline is named for what it is, the old name stays an
// alias; every matcher says what it needs, and the check needs no frame.
TEST_F(LostXMatcherTest, HonestNamesAndCapabilities) {
  RegisterBaselinePlaceMatchers();
  EXPECT_EQ(CreatePlaceMatcher("netvlad_top1")->Name(), "vlad_top1");
  EXPECT_EQ(CreatePlaceMatcher("vlad_top1")->Name(), "vlad_top1");
  EXPECT_EQ(CanonicalPlaceMatcherName("netvlad_top1"), "vlad_top1");
  EXPECT_EQ(CanonicalPlaceMatcherName("lostx"), "lostx");
  const auto names = PlaceMatcherNames();
  EXPECT_EQ(std::count(names.begin(), names.end(), "netvlad_top1"), 0);
  EXPECT_EQ(std::count(names.begin(), names.end(), "vlad_top1"), 1);
  EXPECT_TRUE(CreatePlaceMatcher("lostx")->Capabilities().needs_labels);
  EXPECT_TRUE(CreatePlaceMatcher("lostx_no_layout")->Capabilities().needs_labels);
  for (const char* name : {"seq2single", "seq2single+layout", "vlad_top1"})
    EXPECT_FALSE(CreatePlaceMatcher(name)->Capabilities().needs_labels) << name;
  EXPECT_TRUE(CreatePlaceMatcher("seq2single+layout")->Capabilities().uses_depth);
  const std::string help = PlaceMatcherHelp();
  EXPECT_NE(help.find("netvlad_top1: old name of vlad_top1"), std::string::npos) << help;
  // A dataset without label maps: lostx is refused by the capability check, seq2single is not.
  testing_util::TempDir tmp;
  testing_util::WriteDatasetHeader(tmp.path() / "ds", "a", 1);
  const Dataset ds = Dataset::Open(tmp.path() / "ds");
  try {
    CheckCapabilities(*CreatePlaceMatcher("lostx"), &ds, "a", "front", "a", "front");
    FAIL() << "lostx accepted a dataset without labels";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs label maps"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CheckCapabilities(*CreatePlaceMatcher("seq2single+layout"), &ds, "a", "front", "a", "front"));
  EXPECT_THROW(CheckCapabilities(*CreatePlaceMatcher("lostx"), nullptr, "", "", "", ""), InputError);
}

}  // namespace
}  // namespace janus
