#include "core/dataset.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/io.h"
#include "core/rng.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::TempDir;

struct Fixture {
  DatasetInfo info;
  TraverseInfo traverse;
  std::vector<FramePose> poses;
  MountedCamera front;
  std::vector<cv::Mat> rgb, depth, labels;
};

Fixture MakeFixture() {
  Fixture f;
  f.info.name = "roundtrip";
  f.info.generator_version = "test";
  f.info.seed = 1234567890123ULL;
  f.info.traverses = {"t0"};
  f.traverse.name = "t0";
  f.traverse.condition = "overcast_summer";
  f.traverse.condition_params = {{"sun_elevation_deg", 35.5}, {"fog_density", 0.0123456789}};
  f.traverse.direction = "backward";
  f.traverse.frame_spacing_m = 2.5;
  f.traverse.num_frames = 3;
  f.traverse.cameras = {"front"};
  f.traverse.extra = {{"source", "unit test"}};
  Rng rng(7);
  for (int i = 0; i < 3; ++i) {
    FramePose p;
    p.frame = i;
    p.t = 0.1 * i + 1e-9;
    p.distance_m = 2.5 * i + 1.0 / 3.0;
    p.world_from_vehicle = VehiclePose({rng.Normal(), rng.Normal(), 0.0}, rng.Uniform(-3, 3),
                                       rng.Normal(0, 0.01));
    p.gps = {rng.Normal(), rng.Normal()};
    f.poses.push_back(p);
  }
  f.front.name = "front";
  f.front.camera = Camera::FromHorizontalFov(16, 12, 65.0);
  f.front.camera_from_vehicle = VehiclePose({0.1, -0.2, 1.6}, 0.3, 0.1, -0.05);
  for (int i = 0; i < 3; ++i) {
    cv::Mat rgb(12, 16, CV_8UC3), d(12, 16, CV_32FC1), l(12, 16, CV_8UC1);
    cv::randu(rgb, 0, 255);
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 16; ++c) {
        d.at<float>(r, c) = (r == 0) ? 0.0f : static_cast<float>(rng.Uniform(0.5, 120.0));
        l.at<unsigned char>(r, c) = static_cast<unsigned char>(LabelTable()[(r + c) % 14].first);
      }
    f.rgb.push_back(rgb);
    f.depth.push_back(d);
    f.labels.push_back(l);
  }
  return f;
}

void WriteFixture(const Fixture& f, const std::filesystem::path& root) {
  DatasetWriter w(root);
  w.WriteInfo(f.info);
  w.WriteTraverse(f.traverse);
  w.WritePoses("t0", f.poses);
  w.WriteCalib("t0", f.front);
  for (int i = 0; i < 3; ++i) {
    w.WriteRgb("t0", "front", i, f.rgb[i]);
    w.WriteDepth("t0", "front", i, f.depth[i]);
    w.WriteLabels("t0", "front", i, f.labels[i]);
  }
}

bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(Dataset, RoundTripIsExact) {
  TempDir tmp;
  const Fixture f = MakeFixture();
  WriteFixture(f, tmp.path());
  const Dataset d = Dataset::Open(tmp.path());
  EXPECT_EQ(d.info().name, "roundtrip");
  EXPECT_EQ(d.info().seed, f.info.seed);
  EXPECT_EQ(d.info().traverses, f.info.traverses);
  const TraverseInfo t = d.ReadTraverse("t0");
  EXPECT_EQ(t.condition, f.traverse.condition);
  EXPECT_EQ(t.condition_params, f.traverse.condition_params);
  EXPECT_EQ(t.direction, "backward");
  EXPECT_EQ(t.frame_spacing_m, 2.5);
  EXPECT_EQ(t.num_frames, 3);
  EXPECT_EQ(t.cameras, f.traverse.cameras);
  EXPECT_EQ(t.extra, f.traverse.extra);
  const auto poses = d.ReadPoses("t0");
  ASSERT_EQ(poses.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(poses[i].t, f.poses[i].t);
    EXPECT_EQ(poses[i].distance_m, f.poses[i].distance_m);
    EXPECT_EQ(poses[i].world_from_vehicle.translation, f.poses[i].world_from_vehicle.translation);
    EXPECT_EQ(poses[i].world_from_vehicle.rotation.coeffs(),
              f.poses[i].world_from_vehicle.rotation.coeffs());
    EXPECT_EQ(poses[i].gps, f.poses[i].gps);
  }
  const MountedCamera c = d.ReadCalib("t0", "front");
  EXPECT_EQ(c.camera.K, f.front.camera.K);
  EXPECT_EQ(c.camera.width, 16);
  EXPECT_EQ(c.camera.height, 12);
  EXPECT_TRUE(c.camera_from_vehicle.Matrix().isApprox(f.front.camera_from_vehicle.Matrix(), 1e-15));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SameMat(d.ReadRgb("t0", "front", i), f.rgb[i]));
    EXPECT_TRUE(SameMat(d.ReadDepth("t0", "front", i), f.depth[i]));
    EXPECT_TRUE(SameMat(d.ReadLabels("t0", "front", i), f.labels[i]));
  }
}

TEST(Dataset, DepthReadsBackThroughImread) {
  TempDir tmp;
  const Fixture f = MakeFixture();
  WriteFixture(f, tmp.path());
  const cv::Mat m = cv::imread((tmp.path() / "t0/front/depth/000001.exr").string(),
                               cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_32FC1);
  EXPECT_TRUE(SameMat(m, f.depth[1]));
}

TEST(Dataset, NoTemporaryFilesLeft) {
  TempDir tmp;
  WriteFixture(MakeFixture(), tmp.path());
  for (const auto& e : std::filesystem::recursive_directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Dataset, MissingFrameNamesTheFile) {
  TempDir tmp;
  WriteFixture(MakeFixture(), tmp.path());
  const Dataset d = Dataset::Open(tmp.path());
  try {
    d.ReadDepth("t0", "front", 7);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000007.exr"), std::string::npos) << e.what();
  }
}

TEST(Dataset, TruncatedDepthIsAnInputError) {
  TempDir tmp;
  WriteFixture(MakeFixture(), tmp.path());
  const auto p = tmp.path() / "t0/front/depth/000000.exr";
  const std::string bytes = ReadFile(p);
  WriteFileAtomic(p, bytes.substr(0, bytes.size() / 2));
  const Dataset d = Dataset::Open(tmp.path());
  EXPECT_THROW(d.ReadDepth("t0", "front", 0), InputError);
}

TEST(Dataset, NanDepthIsRejectedOnRead) {
  TempDir tmp;
  WriteFixture(MakeFixture(), tmp.path());
  // Write a NaN bypassing the writer's check, using the raw EXR path.
  cv::Mat d(4, 4, CV_32FC1, cv::Scalar(1.0f));
  d.at<float>(2, 3) = std::numeric_limits<float>::quiet_NaN();
  const auto p = tmp.path() / "nan.exr";
  cv::imwrite(p.string(), d);
  try {
    ReadDepthExr(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row 2 col 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteDepthExr(tmp.path() / "x.exr", d), Failure);
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "x.exr"));
}

TEST(Dataset, MalformedPosesNameTheLine) {
  TempDir tmp;
  WriteFixture(MakeFixture(), tmp.path());
  const auto p = tmp.path() / "t0/poses.csv";
  std::string s = ReadFile(p);
  s += "3,0,0,abc,0,0,1,0,0,0,0,0\n";
  WriteFileAtomic(p, s);
  try {
    Dataset::Open(tmp.path()).ReadPoses("t0");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses.csv:5: field 'x'"), std::string::npos) << e.what();
  }
}

// An interpolated condition names its presets and degree in traverse.yaml (the sweep's
// condition_from / condition_to / alpha columns come from here, not from the name).
TEST(Dataset, InterpolatedConditionRoundTripsAndComesWhole) {
  TempDir tmp;
  Fixture f = MakeFixture();
  f.traverse.condition = "overcast_autumn_to_night_autumn_0.33";
  f.traverse.condition_from = "overcast_autumn";
  f.traverse.condition_to = "night_autumn";
  f.traverse.condition_alpha = 1.0 / 3.0;
  WriteFixture(f, tmp.path());
  TraverseInfo t = Dataset::Open(tmp.path()).ReadTraverse("t0");
  EXPECT_EQ(t.condition_from, "overcast_autumn");
  EXPECT_EQ(t.condition_to, "night_autumn");
  EXPECT_EQ(t.condition_alpha, 1.0 / 3.0);  // Shortest round-trip text: exact.

  // A plain condition has none of the keys.
  WriteFixture(MakeFixture(), tmp.path());
  t = Dataset::Open(tmp.path()).ReadTraverse("t0");
  EXPECT_TRUE(t.condition_from.empty());
  EXPECT_EQ(ReadFile(tmp.path() / "t0/traverse.yaml").find("condition_alpha"), std::string::npos);

  // Partial, unsafe or out-of-range: InputError naming the file and the key.
  WriteFixture(f, tmp.path());
  const auto yaml = tmp.path() / "t0/traverse.yaml";
  const std::string good = ReadFile(yaml);
  auto refused = [&](const std::string& from, const std::string& to, const std::string& key) {
    std::string s = good;
    const size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    WriteFileAtomic(yaml, s);
    try {
      Dataset::Open(tmp.path()).ReadTraverse("t0");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("traverse.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  };
  refused("condition_to: night_autumn\n", "", "condition_from");
  refused("condition_alpha: 0.3333333333333333\n", "", "condition_from");
  refused("condition_alpha: 0.3333333333333333", "condition_alpha: 1.5", "condition_alpha");
  refused("condition_alpha: 0.3333333333333333", "condition_alpha: .nan", "condition_alpha");
  refused("condition_to: night_autumn", "condition_to: \"a`id`\"", "condition_to");
}

}  // namespace
}  // namespace janus
