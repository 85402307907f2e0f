#include "matcher/depth/depth_source.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/npz.h"
#include "core/options.h"
#include "core/rng.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

constexpr int kW = 64, kH = 48, kFrames = 4;

// The depth source options a YAML text (named `file` in errors) gives, every key read.
DepthSourceOptions ReadOptionsFromYaml(const std::string& text, const std::string& file) {
  YamlMap map(LoadYamlString(text, file), file);
  DepthSourceOptions o;
  ReadDepthSourceOptions(&map, &o);
  map.Finish();
  return o;
}

// The options as EmitDepthSourceOptions writes them, in a map of their own.
std::string EmitOptions(const DepthSourceOptions& o) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitDepthSourceOptions(e, o);
  e << YAML::EndMap;
  return e.c_str();
}

// A one-traverse dataset with a front camera (rgb, depth, labels) and no right camera.
cv::Mat GtDepth(int frame) {
  cv::Mat d(kH, kW, CV_32FC1);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c)
      d.at<float>(r, c) = r < 8 ? 0.0f : static_cast<float>(2.0 + 0.7 * c + 0.3 * r + frame);
  return d;
}

void WriteDataset(const fs::path& root) {
  testing_util::WriteDatasetHeader(root, "t0", kFrames, "depth_source_test");
  DatasetWriter w(root);
  std::vector<FramePose> poses(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    poses[i].frame = i;
    poses[i].world_from_vehicle = VehiclePose({2.0 * i, 0, 0}, 0);
  }
  w.WritePoses("t0", poses);
  MountedCamera cam;
  cam.name = "front";
  cam.camera = Camera::FromHorizontalFov(kW, kH, 65);
  cam.camera_from_vehicle = VehiclePose({1, 0, 1.5}, 0);
  w.WriteCalib("t0", cam);
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat rgb(kH, kW, CV_8UC3, cv::Scalar(10 * i, 80, 160));
    w.WriteRgb("t0", "front", i, rgb);
    w.WriteDepth("t0", "front", i, GtDepth(i));
    w.WriteLabels("t0", "front", i, cv::Mat(kH, kW, CV_8UC1, cv::Scalar(kRoad)));
  }
}

class DepthSourceTest : public ::testing::Test {
 protected:
  void SetUp() override { WriteDataset(tmp_.path() / "ds"); }
  fs::path root() const { return tmp_.path() / "ds"; }
  TempDir tmp_;
};

std::string ErrorOf(const std::function<void()>& fn) { return testing_util::InputErrorOf(fn); }

TEST_F(DepthSourceTest, GtReturnsTheDatasetDepth) {
  const Dataset ds = Dataset::Open(root());
  auto src = DepthSource::Create(DepthSourceOptions());
  EXPECT_EQ(src->Name(), "gt");
  src->Validate(ds, "t0", "front");
  const cv::Mat d = src->Depth(ds, "t0", "front", 2);
  EXPECT_EQ(cv::norm(d, GtDepth(2), cv::NORM_INF), 0.0);
}

TEST_F(DepthSourceTest, NoisyIsSeededPerFrameAndKeepsSky) {
  const Dataset ds = Dataset::Open(root());
  DepthSourceOptions o;
  o.type = "noisy";
  o.noisy.models = {{"multiplicative_gaussian", 0.1}};
  o.noisy.seed = 3;
  auto src = DepthSource::Create(o);
  const cv::Mat a = src->Depth(ds, "t0", "front", 1);
  const cv::Mat b = DepthSource::Create(o)->Depth(ds, "t0", "front", 1);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  const cv::Mat gt = GtDepth(1);
  EXPECT_GT(cv::norm(a, gt, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(a.rowRange(0, 8)), 0);
  o.noisy.seed = 4;
  EXPECT_GT(cv::norm(a, DepthSource::Create(o)->Depth(ds, "t0", "front", 1), cv::NORM_INF), 0.0);
}

TEST_F(DepthSourceTest, ExternalReadsExrAndScaledPng) {
  const Dataset ds = Dataset::Open(root());
  const fs::path exr = tmp_.path() / "exr", png = tmp_.path() / "png";
  for (int i = 0; i < kFrames; ++i) {
    WriteDepthExr(exr / "t0" / "front" / (FrameName(i) + ".exr"), GtDepth(i) * 0.5);
    cv::Mat u16;
    GtDepth(i).convertTo(u16, CV_16UC1, 256.0);
    WriteImage(png / "t0" / "front" / (FrameName(i) + ".png"), u16);
  }
  DepthSourceOptions o;
  o.type = "external";
  o.external.root = exr.string();
  auto src = DepthSource::Create(o);
  src->Validate(ds, "t0", "front");
  EXPECT_LT(cv::norm(src->Depth(ds, "t0", "front", 3), GtDepth(3) * 0.5, cv::NORM_INF), 1e-6);
  o.external.root = png.string();
  o.external.format = "png16";
  src = DepthSource::Create(o);
  src->Validate(ds, "t0", "front");
  // 16-bit PNG at 1/256 m: within half a unit.
  EXPECT_LE(cv::norm(src->Depth(ds, "t0", "front", 3), GtDepth(3), cv::NORM_INF), 0.5 / 256 + 1e-6);
}

TEST_F(DepthSourceTest, ExternalReadsNpz) {
  const Dataset ds = Dataset::Open(root());
  const fs::path npz = tmp_.path() / "npz";
  for (int i = 0; i < kFrames; ++i) {
    const cv::Mat d = GtDepth(i) * 2.0;
    WriteNpz(npz / "t0" / "front" / (FrameName(i) + ".npz"),
             {{"pred", NpyArray::FromFloat({1, kH, kW}, d.ptr<float>(0))}}, /*compress=*/i % 2);
  }
  DepthSourceOptions o;
  o.type = "external";
  o.external.root = npz.string();
  o.external.format = "npz";
  o.external.npz_key = "pred";
  auto src = DepthSource::Create(o);
  src->Validate(ds, "t0", "front");
  for (int i : {0, 1})
    EXPECT_EQ(cv::norm(src->Depth(ds, "t0", "front", i), GtDepth(i) * 2.0, cv::NORM_INF), 0.0);
  o.external.npz_key = "depth";
  EXPECT_NE(ErrorOf([&] { DepthSource::Create(o)->Depth(ds, "t0", "front", 0); }).find("depth"),
            std::string::npos);
  // A NaN depth is bad input naming the file and the pixel.
  cv::Mat bad = GtDepth(0);
  bad.at<float>(10, 7) = std::nanf("");
  const fs::path bad_file = npz / "t0" / "front" / "000000.npz";
  WriteNpz(bad_file, {{"pred", NpyArray::FromFloat({kH, kW}, bad.ptr<float>(0))}});
  o.external.npz_key = "pred";
  EXPECT_EQ(ErrorOf([&] { DepthSource::Create(o)->Depth(ds, "t0", "front", 0); }),
            bad_file.string() + ": depth at pixel (7, 10) is nan. Violated constraint: finite and >= 0");
}

TEST_F(DepthSourceTest, ExternalMissingFrameNamesTheFile) {
  const Dataset ds = Dataset::Open(root());
  const fs::path exr = tmp_.path() / "exr";
  for (int i = 0; i < kFrames; ++i)
    if (i != 2) WriteDepthExr(exr / "t0" / "front" / (FrameName(i) + ".exr"), GtDepth(i));
  DepthSourceOptions o;
  o.type = "external";
  o.external.root = exr.string();
  auto src = DepthSource::Create(o);
  const std::string missing = (exr / "t0" / "front" / "000002.exr").string();
  EXPECT_EQ(ErrorOf([&] { src->Validate(ds, "t0", "front"); }),
            missing + ": missing external depth frame (1 of 4 frames of t0/front missing)");
  EXPECT_EQ(ErrorOf([&] { src->Depth(ds, "t0", "front", 2); }),
            missing + ": missing external depth frame");
}

TEST_F(DepthSourceTest, ExternalSizeMismatchIsAnErrorUnlessResized) {
  const Dataset ds = Dataset::Open(root());
  const fs::path exr = tmp_.path() / "exr";
  cv::Mat half;
  cv::resize(GtDepth(0), half, {kW / 2, kH / 2}, 0, 0, cv::INTER_NEAREST);
  WriteDepthExr(exr / "t0" / "front" / "000000.exr", half);
  DepthSourceOptions o;
  o.type = "external";
  o.external.root = exr.string();
  EXPECT_NE(ErrorOf([&] { DepthSource::Create(o)->Depth(ds, "t0", "front", 0); })
                .find("depth map is 32x24 but camera 'front' is 64x48"),
            std::string::npos);
  o.external.resize = true;
  const cv::Mat d = DepthSource::Create(o)->Depth(ds, "t0", "front", 0);
  EXPECT_EQ(d.size(), cv::Size(kW, kH));
  EXPECT_EQ(d.at<float>(20, 10), half.at<float>(10, 5));
}

TEST_F(DepthSourceTest, StereoWithoutARightCameraNamesTheMissingFolder) {
  const Dataset ds = Dataset::Open(root());
  DepthSourceOptions o;
  o.type = "stereo";
  auto src = DepthSource::Create(o);
  const std::string err = ErrorOf([&] { src->Validate(ds, "t0", "front"); });
  EXPECT_NE(err.find((root() / "t0" / "front_right").string() + "/rgb is missing"),
            std::string::npos)
      << err;
}

TEST(DepthSourceOptions, UnknownTypeAndYamlErrors) {
  DepthSourceOptions o;
  o.type = "sterio";
  EXPECT_EQ(ErrorOf([&] { DepthSource::Create(o); }),
            "DepthSourceOptions::type = 'sterio': unknown depth source (did you mean "
            "'stereo'?); valid: gt, noisy, stereo, external, learned");
  EXPECT_EQ(ErrorOf([] {
              ReadOptionsFromYaml("type: noisy\nnoisy:\n  preset: monocular-like\n  models:\n    - {type: holes, "
                                  "severity: 0.2}\nstereo:\n  block_size: 4\n",
                                  "src.yaml");
            }),
            "src.yaml:7: key 'stereo.block_size': StereoDepthOptions::block_size = 4. Violated "
            "constraint: block_size >= 1 && block_size % 2 == 1");
  const DepthSourceOptions y = ReadOptionsFromYaml(
      "type: noisy\nnoisy:\n  preset: monocular-like\n  seed: 8\n  models:\n    - {type: holes, severity: 0.2}\n",
      "ok.yaml");
  EXPECT_EQ(y.type, "noisy");
  EXPECT_EQ(ErrorOf([] { ReadOptionsFromYaml("type: external\nexternal:\n  root: /tmp\n  format: tiff\n", "e.yaml"); }),
            "e.yaml:4: key 'external.format': ExternalDepthOptions::format = 'tiff': unknown "
            "format; valid: exr, png16, npz");
  EXPECT_EQ(y.noisy.ResolvedModels().size(), 6u);
  EXPECT_EQ(y.Describe(),
            "type=noisy seed=8 baseline_m=0.54000000000000004 models=[edge_bleeding:2,"
            "range_limit:80,scale:0.10000000000000001,multiplicative_gaussian:0.080000000000000002,"
            "inverse_depth_gaussian:0.002,holes:0.20000000000000001]");
}

// Every field of the stereo, external and learned maps, none at its default, survives
// EmitDepthSourceOptions -> ReadDepthSourceOptions, and Describe() (the cache key) names each
// field in the form the caches of earlier versions were keyed by.
TEST(DepthSourceOptions, EveryFieldRoundTripsAndKeysTheCache) {
  auto round_trip = [](const DepthSourceOptions& o) { return ReadOptionsFromYaml(EmitOptions(o), "emitted.yaml"); };
  DepthSourceOptions st;
  st.type = "stereo";
  st.stereo.right_suffix = "_r";
  st.stereo.min_depth_m = 3.5;
  st.stereo.num_disparities = 32;
  st.stereo.block_size = 7;
  st.stereo.uniqueness_ratio = 12;
  st.stereo.speckle_window_size = 50;
  st.stereo.speckle_range = 3;
  st.stereo.disp12_max_diff = -1;
  st.stereo.pre_filter_cap = 31;
  const DepthSourceOptions st2 = round_trip(st);
  EXPECT_EQ(st2.stereo.right_suffix, "_r");
  EXPECT_EQ(st2.stereo.min_depth_m, 3.5);
  EXPECT_EQ(st2.stereo.num_disparities, 32);
  EXPECT_EQ(st2.stereo.block_size, 7);
  EXPECT_EQ(st2.stereo.uniqueness_ratio, 12);
  EXPECT_EQ(st2.stereo.speckle_window_size, 50);
  EXPECT_EQ(st2.stereo.speckle_range, 3);
  EXPECT_EQ(st2.stereo.disp12_max_diff, -1);
  EXPECT_EQ(st2.stereo.pre_filter_cap, 31);
  EXPECT_EQ(st2.Describe(),
            "type=stereo right_suffix=_r min_depth_m=3.5 num_disparities=32 block_size=7 "
            "uniqueness_ratio=12 speckle_window_size=50 speckle_range=3 disp12_max_diff=-1 "
            "pre_filter_cap=31");

  DepthSourceOptions ex;
  ex.type = "external";
  ex.external.root = "/data/depth";
  ex.external.format = "png16";
  ex.external.png_scale_m = 0.001;
  ex.external.npz_key = "d";
  ex.external.resize = true;
  const DepthSourceOptions ex2 = round_trip(ex);
  EXPECT_EQ(ex2.external.root, "/data/depth");
  EXPECT_EQ(ex2.external.format, "png16");
  EXPECT_EQ(ex2.external.png_scale_m, 0.001);
  EXPECT_EQ(ex2.external.npz_key, "d");
  EXPECT_TRUE(ex2.external.resize);
  EXPECT_EQ(ex2.Describe(), "type=external root=/data/depth format=png16 png_scale_m=0.001 resize=true");

  DepthSourceOptions le;
  le.type = "learned";
  le.learned.model = "m.yaml";
  le.learned.align = "median";
  le.learned.align_max_depth_m = 40;
  EXPECT_EQ(EmitOptions(le), "type: learned\nlearned:\n  model: m.yaml\n  align: median\n  align_max_depth_m: 40");
  const DepthSourceOptions le2 = round_trip(le);
  EXPECT_EQ(le2.learned.model, "m.yaml");
  EXPECT_EQ(le2.learned.align, "median");
  EXPECT_EQ(le2.learned.align_max_depth_m, 40);
}

// The CLI end to end: gt against itself is perfect; bad input exits 2 with one line.
TEST_F(DepthSourceTest, EvaluateDepthCli) {
  const fs::path out = tmp_.path() / "q.csv", frames = tmp_.path() / "frames.csv";
  auto r = RunJanus("-q evaluate-depth " + root().string() + " -t t0 -c front --source gt --out " +
                    out.string() + " --frames-out " + frames.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadFile(out);
  EXPECT_NE(csv.find("\nt0,front,gt,raw,all,4,10240,10240,1,0,0,0,0,1,1,1\n"), std::string::npos)
      << csv;
  EXPECT_NE(ReadFile(frames).find("\nt0,front,3,1,0,"), std::string::npos) << ReadFile(frames);

  r = RunJanus("-q evaluate-depth " + root().string() +
               " -t t0 --source noisy --noise multiplicative_gaussian=0.1 --seed 1 -j 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto r2 = RunJanus("-q evaluate-depth " + root().string() +
                           " -t t0 --source noisy --noise multiplicative_gaussian=0.1 --seed 1 -j 2");
  EXPECT_EQ(r.out, r2.out);  // Byte-identical whatever the thread count.
  EXPECT_NE(r.out.find("t0,front,noisy,raw,all,4,10240,"), std::string::npos) << r.out;
  // Without --traverse: every traverse with the camera's depth (here t0 only).
  const auto all = RunJanus("-q evaluate-depth " + root().string() +
                            " --source noisy --noise multiplicative_gaussian=0.1 --seed 1");
  EXPECT_EQ(all.out, r.out);

  for (const std::string& bad : std::vector<std::string>{
           "--source laser", "--source noisy --noise multiplicative_gaussian=-0.5",
           "--source stereo", "--source noisy --preset mono", "--source gt -t t9",
        "--source gt -c rear",
        "--source external --external-root " + (tmp_.path() / "nothing").string()}) {
    r = RunJanus("-q evaluate-depth " + root().string() + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_EQ(r.err.rfind("janus: error: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace janus
