// A hostile dataset or seq2single folder reaching the matcher:
// num_frames that disagrees with the frames on disk, a feature cache symlinked out of the
// dataset, a depthData array of the wrong (or absurd) H x W.
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/npz.h"
#include "matcher/builtin_features.h"
#include "matcher/pipeline.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;
using ::testing::HasSubstr;

// Traverse "a", camera front, `frames` 64 x 48 frames with depth, `declared` in traverse.yaml.
void WriteDataset(const fs::path& root, int frames, int declared) {
  testing_util::WriteDatasetHeader(root, "a", declared, "tiny");
  DatasetWriter w(root);
  MountedCamera mc;
  mc.name = "front";
  mc.camera = Camera::FromHorizontalFov(64, 48, 90);
  w.WriteCalib("a", mc);
  std::vector<FramePose> poses(declared);
  for (int f = 0; f < declared; ++f) poses[f].frame = f;
  w.WritePoses("a", poses);
  for (int f = 0; f < frames; ++f) {
    cv::Mat img(48, 64, CV_8UC3);
    cv::randu(img, 0, 255);
    w.WriteRgb("a", "front", f, img);
    w.WriteDepth("a", "front", f, cv::Mat(48, 64, CV_32FC1, cv::Scalar(3)));
  }
}

LoadOptions Small() {
  LoadOptions o;
  o.features.Backend<BuiltinFeatureOptions>().channels = 8;
  o.threads = 1;
  return o;
}

std::string ErrorOf(const std::function<void()>& f) { return testing_util::InputErrorOf(f); }

TEST(PipelineHostile, NumFramesMustMatchTheFramesOnDisk) {
  TempDir tmp;
  WriteDataset(tmp.path() / "ds", 5, 3);  // 5 frames on disk, traverse.yaml says 3
  const TraverseSource src = TraverseSource::InDataset(tmp.path() / "ds", "a");
  EXPECT_THAT(ErrorOf([&] { LoadTraverse(src, Small()); }),
              HasSubstr("key 'num_frames': 3, but"));
}

TEST(PipelineHostile, FeatureCacheSymlinkedOutsideIsRefused) {
  TempDir tmp, outside;
  WriteDataset(tmp.path() / "ds", 3, 3);
  fs::create_directory_symlink(outside.path(), tmp.path() / "ds/cache");
  const TraverseSource src = TraverseSource::InDataset(tmp.path() / "ds", "a");
  EXPECT_THAT(ErrorOf([&] { LoadTraverse(src, Small()); }), HasSubstr("outside"));
  EXPECT_TRUE(fs::is_empty(outside.path()));
}

// seq2single's layout takes a keypoint from every channel: tensors whose last channels only
// describe (a learned model's cell_context_weight) are refused before anything is written.
TEST(PipelineHostile, ExportRefusesTensorsWithDescriptorOnlyChannels) {
  TempDir tmp;
  WriteDataset(tmp.path() / "ds", 3, 3);
  const auto t = LoadTraverse(TraverseSource::InDataset(tmp.path() / "ds", "a"), Small());
  ASSERT_GT(t->match.tensors.at(0).channels, 1);
  for (TensorView& v : t->match.tensors) v.keypoint_channels = v.channels - 1;
  VladOptions vo;
  vo.num_clusters = 2;
  const std::string error = ErrorOf([&] { ExportSeq2Single(*t, tmp.path() / "s2s", "a_front", vo); });
  EXPECT_THAT(error, HasSubstr("give keypoints"));
  EXPECT_THAT(error, HasSubstr("Violated constraint"));
  EXPECT_FALSE(fs::exists(tmp.path() / "s2s"));
}

TEST(PipelineHostile, DepthDataOfTheWrongSizeIsRefusedBeforeInflating) {
  TempDir tmp;
  WriteDataset(tmp.path() / "ds", 3, 3);
  const TraverseSource src = TraverseSource::InDataset(tmp.path() / "ds", "a");
  const auto t = LoadTraverse(src, Small());
  VladOptions vo;
  vo.num_clusters = 2;
  ExportSeq2Single(*t, tmp.path() / "s2s", "a_front", vo);
  TraverseSource back;
  back.seq2single_root = tmp.path() / "s2s";
  ASSERT_EQ(ErrorOf([&] { LoadTraverse(back, Small()); }), "");
  const fs::path depth = tmp.path() / "s2s/depthData/a_front.npz";
  // 3 maps 20000 wide: over the image limit (a deflate of zeros; refused from its header).
  std::vector<float> zeros(static_cast<size_t>(3) * 40 * 20000, 0.f);
  WriteNpz(depth, {{"arr_0", NpyArray::FromFloat({3, 40, 20000}, zeros.data())}}, true);
  zeros = {};
  EXPECT_THAT(ErrorOf([&] { LoadTraverse(back, Small()); }),
              HasSubstr("depth maps are 20000x40 (W x H). Violated constraint"));
  // The wrong number of frames.
  std::vector<float> two(2 * 48 * 64, 1.f);
  WriteNpz(depth, {{"arr_0", NpyArray::FromFloat({2, 48, 64}, two.data())}}, true);
  EXPECT_THAT(ErrorOf([&] { LoadTraverse(back, Small()); }), HasSubstr("N = 3 frames"));
}

}  // namespace
}  // namespace janus
