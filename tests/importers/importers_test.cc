// The importers (importers/) against datasets whose content is known: image folders with
// ground truth by index or CSV, and a small SYNTHIA-SEQS folder written here (16-bit depth
// in centimetres, column-major y-up camera poses).
#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "analysis/ground_truth.h"
#include "core/dataset.h"
#include "core/error.h"
#include "importers/image_folders.h"
#include "importers/import_util.h"
#include "importers/synthia.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;

namespace janus::importers {
namespace {

void WriteImage(const fs::path& p, int w, int h, cv::Scalar bgr) {
  fs::create_directories(p.parent_path());
  ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(h, w, CV_8UC3, bgr)));
}

void WriteText(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

TEST(ListImages, NumericStemsInNumericOrderElseByName) {
  testing_util::TempDir t;
  for (const char* n : {"10.png", "2.jpg", "1.PNG", "notes.txt"}) WriteText(t.path() / "a" / n, "x");
  const auto a = ListImages(t.path() / "a");
  ASSERT_EQ(a.size(), 3u);  // notes.txt is not an image
  EXPECT_EQ(a[0].filename(), "1.PNG");
  EXPECT_EQ(a[1].filename(), "2.jpg");
  EXPECT_EQ(a[2].filename(), "10.png");
  // A stem too long for any integer type still sorts by value (no overflow, no throw).
  for (const char* n : {"900000000000000000000000000001.png", "0000000000000000000000000000000000000009.png"})
    WriteText(t.path() / "b" / n, "x");
  const auto b = ListImages(t.path() / "b");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].filename(), "0000000000000000000000000000000000000009.png");
  for (const char* n : {"img10.png", "img2.png"}) WriteText(t.path() / "c" / n, "x");
  EXPECT_EQ(ListImages(t.path() / "c")[0].filename(), "img10.png");  // by name
  fs::create_directories(t.path() / "empty");
  EXPECT_THROW(ListImages(t.path() / "empty"), InputError);
  EXPECT_THROW(ListImages(t.path() / "missing"), InputError);
}

TEST(DefaultImportSize, EnlargesSmallImagesToTheWorkingWidthKeepingAspect) {
  EXPECT_EQ(DefaultImportSize({64, 32}), cv::Size(320, 160));
  EXPECT_EQ(DefaultImportSize({640, 480}), cv::Size(640, 480));
}

TEST(ImportImageFolders, SameIndexGroundTruthResizedImagesAndAtomicOutput) {
  testing_util::TempDir t;
  const fs::path src = t.path() / "src";
  for (int i = 0; i < 3; ++i) WriteImage(src / "ref" / (std::to_string(i) + ".png"), 64, 48, {10, 20 + i, 30});
  for (int i = 0; i < 2; ++i) WriteImage(src / "query" / (std::to_string(i) + ".png"), 64, 48, {200, 100, 50});
  ImageFoldersImport im;
  im.source = src;
  im.output = t.path() / "out";
  im.gt_same_index = true;
  const std::string summary = ImportImageFolders(im);
  EXPECT_NE(summary.find("3 reference and 2 query images (320x240)"), std::string::npos) << summary;
  const Dataset d = Dataset::Open(im.output);
  EXPECT_EQ(d.info().generator, "janus import images");
  EXPECT_EQ(d.ReadTraverse("ref").num_frames, 3);
  EXPECT_EQ(d.ReadTraverse("query").num_frames, 2);
  const cv::Mat rgb = d.ReadRgb("ref", "front", 2);
  ASSERT_EQ(rgb.size(), cv::Size(320, 240));                  // 64 px enlarged to 320, aspect kept
  EXPECT_EQ(rgb.at<cv::Vec3b>(100, 100), cv::Vec3b(10, 22, 30));  // a uniform image stays uniform
  EXPECT_EQ(d.ReadCalib("ref", "front").camera.width, 320);
  const GroundTruth gt = ReadGroundTruthCsv(GroundTruthCsvPath(d, "ref", "query"), 2, 3);
  ASSERT_EQ(gt.correct.size(), 2u);
  EXPECT_EQ(gt.correct[0], std::vector<int>{0});
  EXPECT_EQ(gt.correct[1], std::vector<int>{1});
  // Nothing is left beside the output (the temporary folder was renamed).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(t.path())) entries += e.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0);
  // A second import into the same, now non-empty, output is refused and leaves it whole.
  EXPECT_THROW(ImportImageFolders(im), InputError);
  EXPECT_EQ(Dataset::Open(im.output).ReadTraverse("ref").num_frames, 3);
}

TEST(ImportImageFolders, GroundTruthCsvByFileNameAndExplicitSize) {
  testing_util::TempDir t;
  const fs::path src = t.path() / "src";
  for (const char* n : {"a.png", "b.png", "c.png"}) WriteImage(src / "ref" / n, 40, 30, {1, 2, 3});
  WriteImage(src / "query" / "q.png", 40, 30, {1, 2, 3});
  WriteText(t.path() / "gt.csv", "q.png,c.png,b\n");
  ImageFoldersImport im;
  im.source = src;
  im.output = t.path() / "out";
  im.gt_csv = t.path() / "gt.csv";
  im.size = "80x48";
  ImportImageFolders(im);
  const Dataset d = Dataset::Open(im.output);
  EXPECT_EQ(d.ReadRgb("query", "front", 0).size(), cv::Size(80, 48));
  const GroundTruth gt = ReadGroundTruthCsv(GroundTruthCsvPath(d, "ref", "query"), 1, 3);
  ASSERT_EQ(gt.correct.size(), 1u);
  std::vector<int> c = gt.correct[0];
  std::sort(c.begin(), c.end());
  EXPECT_EQ(c, (std::vector<int>{1, 2}));
}

TEST(ImportImageFolders, BadArgumentsAreInputErrorsBeforeAnythingIsWritten) {
  testing_util::TempDir t;
  const fs::path src = t.path() / "src";
  WriteImage(src / "ref" / "0.png", 32, 32, {0, 0, 0});
  for (int i = 0; i < 2; ++i) WriteImage(src / "query" / (std::to_string(i) + ".png"), 32, 32, {0, 0, 0});
  ImageFoldersImport im;
  im.source = src;
  im.output = t.path() / "out";
  EXPECT_THROW(ImportImageFolders(im), InputError);  // neither --gt nor --gt-same-index
  im.gt_same_index = true;
  im.gt_csv = t.path() / "gt.csv";
  EXPECT_THROW(ImportImageFolders(im), InputError);  // both
  im.gt_csv.clear();
  try {
    ImportImageFolders(im);  // 2 queries, 1 reference
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--gt-same-index with 2 queries but only 1 references"), std::string::npos)
        << e.what();
  }
  for (const char* size : {"0x10", "10x", "20000x10", "10x10x"}) {
    im.size = size;
    EXPECT_THROW(ImportImageFolders(im), InputError) << size;
  }
  EXPECT_FALSE(fs::exists(im.output));
}

// A SYNTHIA-SEQS folder of two frames: front and rear, depth 12.34 m, labels, and front
// camera poses with the camera's z axis along SYNTHIA's +z (janus +y: yaw 90 degrees).
fs::path WriteSynthiaFolder(const fs::path& root, bool truncate_pose) {
  const fs::path src = root / "SYNTHIA-SEQS-01-SPRING";
  for (const char* cam : {"Omni_F", "Omni_B"})
    for (int f = 0; f < 2; ++f) {
      const std::string file = "00000" + std::to_string(f) + ".png";
      WriteImage(src / "RGB" / "Stereo_Left" / cam / file, 32, 24, {50, 60, 70});
      fs::create_directories(src / "Depth" / "Stereo_Left" / cam);
      EXPECT_TRUE(cv::imwrite((src / "Depth" / "Stereo_Left" / cam / file).string(),
                              cv::Mat(24, 32, CV_16UC1, cv::Scalar(1234))));
      fs::create_directories(src / "GT" / "LABELS" / "Stereo_Left" / cam);
      EXPECT_TRUE(cv::imwrite((src / "GT" / "LABELS" / "Stereo_Left" / cam / file).string(),
                              cv::Mat(24, 32, CV_8UC1, cv::Scalar(3))));
    }
  WriteText(src / "CameraParams" / "intrinsics.txt", "100 16 12\n");
  for (int f = 0; f < 2; ++f) {
    // Column-major 4x4: rotation identity, translation (1, 0.5, 2 + 3 f) in SYNTHIA's y-up frame.
    std::string m = "1 0 0 0  0 1 0 0  0 0 1 0  1 0.5 " + std::to_string(2 + 3 * f) + " 1";
    if (truncate_pose && f == 1) m = "1 0 0 0  0 1 0 0  0 0 1 0  1 0.5 5";
    WriteText(src / "CameraParams" / "Stereo_Left" / "Omni_F" / ("00000" + std::to_string(f) + ".txt"), m);
  }
  return src;
}

TEST(ImportSynthia, DepthInCentimetresLabelsAndYUpPosesMapOntoTheLayout) {
  testing_util::TempDir t;
  const fs::path src = WriteSynthiaFolder(t.path(), false);
  const fs::path out = t.path() / "out";
  EXPECT_NE(ImportSynthia(src, out, "Stereo_Left").find("imported SYNTHIA 2 frames (2 cameras)"), std::string::npos);
  const Dataset d = Dataset::Open(out);
  const TraverseInfo tr = d.ReadTraverse("traverse");
  EXPECT_EQ(tr.condition, "SYNTHIA-SEQS-01-SPRING");
  EXPECT_EQ(tr.cameras, (std::vector<std::string>{"front", "rear"}));
  EXPECT_NEAR(d.ReadDepth("traverse", "rear", 1).at<float>(5, 7), 12.34f, 1e-4);
  EXPECT_EQ(d.ReadLabels("traverse", "front", 0).at<uint8_t>(3, 3), 3);
  EXPECT_DOUBLE_EQ(d.ReadCalib("traverse", "front").camera.K(0, 0), 100);
  EXPECT_DOUBLE_EQ(d.ReadCalib("traverse", "front").camera.K(0, 2), 16);
  const auto poses = d.ReadPoses("traverse");
  ASSERT_EQ(poses.size(), 2u);
  // (x, y) = (x_s, z_s); ground plane; distance along the route.
  EXPECT_NEAR(poses[0].world_from_vehicle.translation.x(), 1, 1e-12);
  EXPECT_NEAR(poses[0].world_from_vehicle.translation.y(), 2, 1e-12);
  EXPECT_NEAR(poses[1].world_from_vehicle.translation.y(), 5, 1e-12);
  EXPECT_NEAR(poses[0].world_from_vehicle.translation.z(), 0, 1e-12);
  EXPECT_NEAR(poses[1].distance_m, 3, 1e-9);
  // The camera looks along SYNTHIA +z = janus +y: the vehicle's x axis points along +y.
  const Eigen::Vector3d forward = poses[0].world_from_vehicle.rotation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.y(), 1, 1e-9);
  EXPECT_NEAR(forward.x(), 0, 1e-9);
}

TEST(ImportSynthia, ATruncatedPoseFileIsAnInputErrorNamingItAndNothingIsWritten) {
  testing_util::TempDir t;
  const fs::path src = WriteSynthiaFolder(t.path(), true);
  const fs::path out = t.path() / "out";
  try {
    ImportSynthia(src, out, "Stereo_Left");
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000001.txt: expected 16 numbers"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(t.path()))
    EXPECT_NE(e.path().filename().string()[0], '.') << "left behind: " << e.path();
}

}  // namespace
}  // namespace janus::importers
