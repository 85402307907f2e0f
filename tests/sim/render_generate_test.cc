// `janus generate` / `janus render` end to end on a tiny world: bad input writes nothing,
// outputs are byte-identical across runs and re-renders, opposing views overlap.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <map>
#include <set>
#include <sstream>

#include "analysis/covisibility.h"
#include "core/dataset.h"
#include "core/io.h"
#include "sim/scene.h"
#include "tests/sim/render_test_util.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

// A 120 m street; three traverses: two forward (different jitter seeds), one backward.
std::string WorldYaml(const std::string& traverse_overrides = "", const std::string& route = "120") {
  return "seed: 3\n"
         "route:\n  length_m: " + route + "\n  end_margin_m: 40\n  intersection_spacing_m: 0\n"
         "rig:\n  width: 96\n  height: 72\n  cameras: [front, rear]\n"
         "traverses:\n"
         "  - name: fwd_a\n    direction: forward\n    condition: overcast_summer\n    frame_spacing_m: 7\n"
         "  - name: fwd_b\n    direction: forward\n    condition: overcast_autumn\n    frame_spacing_m: 7\n" +
         traverse_overrides +
         "  - name: bwd\n    direction: backward\n    condition: night_autumn\n    frame_spacing_m: 7\n";
}

fs::path WriteYaml(const TempDir& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir.path() / name;
  std::ofstream(p) << text;
  return p;
}

class RenderGenerateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_util::EnsureDisplay();
    dir_ = new TempDir();
    const fs::path yaml = WriteYaml(*dir_, "world.yaml", WorldYaml());
    // Two independent runs, concurrently (the time is mostly fsync of atomic writes).
    auto run = [&](const char* out) {
      return RunJanus("-q generate " + yaml.string() + " -o " + (dir_->path() / out).string());
    };
    auto b = std::async(std::launch::async, run, "b");
    const auto ra = run("a");
    const auto rb = b.get();
    ASSERT_EQ(ra.exit_code, 0) << ra.err;
    ASSERT_EQ(rb.exit_code, 0) << rb.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path A() { return dir_->path() / "a"; }
  static TempDir* dir_;
};
TempDir* RenderGenerateTest::dir_ = nullptr;

// Every regular file under `root`, relative path -> bytes.
std::map<std::string, std::string> Files(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadFile(e.path());
  return files;
}

TEST_F(RenderGenerateTest, WritesTheDatasetLayout) {
  const Dataset d = Dataset::Open(A());
  ASSERT_EQ(d.info().traverses, (std::vector<std::string>{"fwd_a", "fwd_b", "bwd"}));
  EXPECT_TRUE(fs::exists(A() / "world" / "scene.json"));
  for (const std::string& t : d.info().traverses) {
    const auto poses = d.ReadPoses(t);
    ASSERT_GE(poses.size(), 8u) << t;
    for (const char* cam : {"front", "rear"}) {
      const MountedCamera calib = d.ReadCalib(t, cam);
      EXPECT_EQ(calib.camera.width, 96);
      for (int f : {0, static_cast<int>(poses.size()) - 1}) {
        EXPECT_EQ(d.ReadRgb(t, cam, f).size(), cv::Size(96, 72));
        const cv::Mat depth = d.ReadDepth(t, cam, f);
        const cv::Mat labels = d.ReadLabels(t, cam, f);
        double lo, hi;
        cv::minMaxLoc(depth, &lo, &hi);
        EXPECT_GE(lo, 0.0);
        EXPECT_GT(hi, 1.0);
        cv::minMaxLoc(labels, &lo, &hi);
        EXPECT_GE(lo, 1.0);   // No void pixel: sky is 1.
        EXPECT_LE(hi, 15.0);  // SYNTHIA ids.
      }
    }
  }
}

TEST_F(RenderGenerateTest, LabelsAreClassIdsOfTheScene) {
  // Every label is the class of some object of the world (or sky): no blended ids.
  const sim::Scene scene = sim::ReadScene(A() / "world" / "scene.json");
  std::set<int> allowed = {kSky};
  for (const auto& o : scene.objects) allowed.insert(o.class_id);
  const Dataset d = Dataset::Open(A());
  std::map<int, long> seen;
  for (const std::string& t : d.info().traverses)
    for (const char* cam : {"front", "rear"})
      for (int f = 0; f < static_cast<int>(d.ReadPoses(t).size()); f += 3) {
        const cv::Mat labels = d.ReadLabels(t, cam, f);
        const cv::Mat depth = d.ReadDepth(t, cam, f);
        for (int v = 0; v < labels.rows; ++v)
          for (int u = 0; u < labels.cols; ++u) {
            const int l = labels.at<uint8_t>(v, u);
            ASSERT_TRUE(allowed.count(l)) << t << "/" << cam << " frame " << f << ": id " << l;
            ASSERT_EQ(l == kSky, depth.at<float>(v, u) == 0.0f) << t << "/" << cam << " frame " << f;
            ++seen[l];
          }
      }
  // The street's main classes all appear.
  for (int id : {kSky, kBuilding, kRoad, kSidewalk, kVegetation, kPole, kLaneMarking})
    EXPECT_GT(seen[id], 0) << "class " << id;
}

TEST_F(RenderGenerateTest, TwoRunsAreByteIdentical) {
  const auto a = Files(A()), b = Files(dir_->path() / "b");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(a.size(), 100u);
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs";
  }
}

TEST_F(RenderGenerateTest, ADifferentSeedGivesADifferentWorld) {
  TempDir tmp;
  const fs::path yaml = WriteYaml(tmp, "w.yaml", WorldYaml());
  const auto r = RunJanus("-q generate " + yaml.string() + " --no-render --seed 4 -o " + (tmp.path() / "c").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadFile(tmp.path() / "c" / "world" / "scene.json"), ReadFile(A() / "world" / "scene.json"));
}

TEST_F(RenderGenerateTest, ReRenderReproducesTheFramesExactly) {
  TempDir tmp;
  fs::copy(A(), tmp.path() / "copy", fs::copy_options::recursive);
  const fs::path copy = tmp.path() / "copy";
  fs::remove(copy / "bwd" / "rear" / "rgb" / "000002.png");
  const auto r = RunJanus("-q render " + copy.string() + " --traverse bwd --camera rear --frames 1:4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int f = 1; f < 4; ++f)
    for (const char* kind : {"rgb", "labels"}) {
      const fs::path rel = fs::path("bwd") / "rear" / kind / (FrameName(f) + ".png");
      EXPECT_EQ(ReadFile(copy / rel), ReadFile(A() / rel)) << rel;
    }
  const auto bad = RunJanus("render " + copy.string() + " --traverse nope");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, ::testing::HasSubstr("nope"));
  EXPECT_EQ(RunJanus("render " + copy.string() + " --frames 5:2").exit_code, 2);
}

TEST_F(RenderGenerateTest, OpposingViewsOverlapFarMoreThanUnrelatedFrames) {
  const Dataset d = Dataset::Open(A());
  const auto fa = d.ReadPoses("fwd_a"), fb = d.ReadPoses("fwd_b"), bw = d.ReadPoses("bwd");
  // Frame of a traverse nearest to route distance s.
  auto at = [](const std::vector<FramePose>& poses, double s) {
    int best = 0;
    for (size_t i = 0; i < poses.size(); ++i)
      if (std::abs(poses[i].distance_m - s) < std::abs(poses[best].distance_m - s)) best = static_cast<int>(i);
    return best;
  };
  const double s = fa[1].distance_m;
  CovisibilityOptions opt;
  auto cov = [&](const std::string& ta, const std::string& ca, int a, const std::string& tb,
                 const std::string& cb, int b) {
    return Covisibility(DatasetView(d, ta, ca, a), DatasetView(d, tb, cb, b), opt).fraction;
  };
  // Front of fwd_a at s looks at the street that the rear of fwd_b sees from s + 35 m.
  const double opposing = cov("fwd_a", "front", at(fa, s), "fwd_b", "rear", at(fb, s + 35));
  // Front of fwd_a at s and front of bwd at s + 35 m (driving the other way) face each other.
  const double head_on = cov("fwd_a", "front", at(fa, s), "bwd", "front", at(bw, s + 35));
  // Unrelated: the rear camera at the same place (looking away), and a front camera 70 m on.
  const double back_to_back = cov("fwd_a", "front", at(fa, s), "fwd_b", "rear", at(fb, s));
  const double far_apart = cov("fwd_a", "front", at(fa, s), "fwd_b", "front", at(fb, s + 70));
  EXPECT_GT(opposing, 0.15);
  EXPECT_GT(head_on, 0.15);
  EXPECT_GT(opposing, 4 * back_to_back);
  EXPECT_GT(head_on, 4 * back_to_back);
  EXPECT_GT(opposing, 2 * far_apart);
  RecordProperty("opposing", std::to_string(opposing));
  RecordProperty("back_to_back", std::to_string(back_to_back));
}

TEST_F(RenderGenerateTest, RearReferenceOverlapPeaksAheadOfTheQuery) {
  // The front camera's view is best matched by a rear camera some way ahead on the route,
  // never by the rear camera at the same place.
  const Dataset d = Dataset::Open(A());
  CovisibilityProfileOptions opt;
  opt.min_offset_m = -14;
  opt.max_offset_m = 70;
  opt.step_m = 7;
  const CovisibilityProfile p = ComputeCovisibilityProfile(d, "fwd_a", "front", "fwd_b", "rear", opt);
  EXPECT_GE(p.peak_offset_m, 14.0);
  EXPECT_GT(p.peak, 0.15);
  for (size_t k = 0; k < p.offsets_m.size(); ++k)
    if (p.offsets_m[k] <= 0) EXPECT_LT(p.mean[k], 0.3 * p.peak) << p.offsets_m[k];
}

struct BadWorld {
  const char* what;
  std::string yaml;
  const char* message;  // Expected in the error.
};

// Frames are written on a thread beside the renderer: a write that fails there still ends
// the run with exit 1 and one line naming the file, and leaves no temporary behind.
TEST_F(RenderGenerateTest, AFrameWriteThatFailsEndsTheRun) {
  TempDir tmp;
  const fs::path copy = tmp.path() / "copy";
  fs::copy(A(), copy, fs::copy_options::recursive);
  const fs::path depth = copy / "bwd" / "rear" / "depth";
  fs::remove_all(depth);
  std::ofstream(depth) << "a file where the depth folder goes\n";
  const auto r = RunJanus("-q render " + copy.string() + " --traverse bwd --camera rear");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr(depth.string()));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& e : fs::recursive_directory_iterator(copy))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(RenderGenerateBadInput, ExitsTwoAndWritesNothing) {
  testing_util::EnsureDisplay();
  const std::vector<BadWorld> cases = {
      {"unknown preset", WorldYaml("  - name: x\n    condition: overcast_sumer\n    frame_spacing_m: 7\n"),
       "overcast_sumer"},
      {"alpha > 1",
       WorldYaml("  - name: x\n    condition: {from: overcast_summer, to: fog, alpha: 1.5}\n"
                 "    frame_spacing_m: 7\n"),
       "alpha"},
      {"spacing <= 0", WorldYaml("  - name: x\n    condition: fog\n    frame_spacing_m: 0\n"),
       "frame_spacing_m"},
      {"route too short", WorldYaml("", "20"), "length_m"},
  };
  for (const BadWorld& c : cases) {
    TempDir tmp;
    const fs::path yaml = WriteYaml(tmp, "bad.yaml", c.yaml);
    const fs::path out = tmp.path() / "out";
    const auto r = RunJanus("generate " + yaml.string() + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr(c.message)) << c.what;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.what << ": one line\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": wrote " << out;
  }
}

}  // namespace
}  // namespace janus
