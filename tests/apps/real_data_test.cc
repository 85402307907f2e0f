// Real data without surprises: `janus import images`, `extract`, `match` and
// `evaluate` on small image folders as a new user runs them: ground truth by index or name,
// nothing half-written, metrics named for what they measure, matcher names and capabilities,
// tiny images, the cached VLAD codebook.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/io.h"
#include "core/rng.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_util::RunJanus;
using testing_util::TempDir;

// A random scene of coloured discs; image i of both sides shows scene i (the query a
// darkened copy), so query i is the place of reference i.
cv::Mat Scene(uint64_t seed, int w, int h) { return testing_util::RandomDiscs(seed, w, h, std::max(2, w / 40), std::max(3, w / 6)); }

// SRC/ref and SRC/query with `n` images named like the corridor dataset (0000000.jpg, ...).
fs::path WriteFolders(const fs::path& src, int n, int w, int h, const std::string& ext = ".jpg") {
  for (const std::string side : {"ref", "query"})
    for (int i = 0; i < n; ++i) {
      cv::Mat img = Scene(100 + i, w, h);
      if (side == "query") img.convertTo(img, -1, 0.9, 0);
      char name[32];
      std::snprintf(name, sizeof(name), "%07d%s", i, ext.c_str());
      fs::create_directories(src / side);
      cv::imwrite((src / side / name).string(), img);
    }
  return src;
}

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

// Files of a folder tree (relative paths), to compare "nothing left behind".
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

// Item 1: one rule for ground-truth fields, in import and evaluate alike.
TEST(RealData, ImportGroundTruthByIndexNameOrStem) {
  TempDir tmp;
  const fs::path src = WriteFolders(tmp.path() / "corridor", 4, 64, 48);
  // 0-based indices, as VPR-Bench and the corridor dataset write them.
  WriteFileAtomic(tmp.path() / "gt.csv", "query,ref\n0,0\n1,1,2\n3,3\n");
  auto r = RunJanus("-q import images " + Q(src) + " -o " + Q(tmp.path() / "a") + " --gt " + Q(tmp.path() / "gt.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(tmp.path() / "a/query/ground_truth_ref.csv"), "query,ref\n0,0\n1,1,2\n3,3\n");
  // The same ground truth by file name, stem and path: the same CSV.
  WriteFileAtomic(tmp.path() / "gt_names.csv", "0000000.jpg,0000000.jpg\n0000001,ref/0000001.jpg,0000002.jpg\n3,0000003\n");
  r = RunJanus("-q import images " + Q(src) + " -o " + Q(tmp.path() / "b") + " --gt " + Q(tmp.path() / "gt_names.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(tmp.path() / "b/query/ground_truth_ref.csv"), "query,ref\n0,0\n1,1,2\n3,3\n");
  // evaluate --gt-csv reads the user's file with names through the same parser.
  WriteFileAtomic(tmp.path() / "m.csv",
                  "query,match,score,candidates,retrieved\n0,0,0.1,0,0\n1,2,0.1,2,2\n2,2,0.1,2,2\n3,1,0.1,1,1\n");
  r = RunJanus("-q evaluate " + Q(tmp.path() / "m.csv") + " --dataset " + Q(tmp.path() / "b") +
               " --ref-traverse ref --query-traverse query --gt-csv " + Q(tmp.path() / "gt_names.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(tmp.path() / "metrics.csv"), HasSubstr("matcher_recall_at_1,,0.5\n"));
  // An index beyond the folder names the file, the line and the frame count.
  WriteFileAtomic(tmp.path() / "bad.csv", "0,0\n1,4\n");
  r = RunJanus("-q import images " + Q(src) + " -o " + Q(tmp.path() / "c") + " --gt " + Q(tmp.path() / "bad.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.csv:2"));
  EXPECT_THAT(r.err, HasSubstr("4 frames"));
}

// Item 1: digits are indices; when numeric file names do not start at 0, a bare number is
// ambiguous and refused instead of silently shifted by one.
TEST(RealData, AmbiguousNumberIsRefused) {
  TempDir tmp;
  for (const std::string side : {"ref", "query"})
    for (int i = 1; i <= 3; ++i) WriteImage(tmp.path() / "src" / side / (std::to_string(i) + ".png"), Scene(i, 64, 48));
  WriteFileAtomic(tmp.path() / "gt.csv", "1,1\n");
  auto r = RunJanus("-q import images " + Q(tmp.path() / "src") + " -o " + Q(tmp.path() / "a") + " --gt " +
                    Q(tmp.path() / "gt.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("gt.csv:1"));
  EXPECT_THAT(r.err, HasSubstr("ambiguous"));
  WriteFileAtomic(tmp.path() / "gt.csv", "1.png,1.png\n3.png,2.png\n");
  r = RunJanus("-q import images " + Q(tmp.path() / "src") + " -o " + Q(tmp.path() / "b") + " --gt " +
               Q(tmp.path() / "gt.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadFile(tmp.path() / "b/query/ground_truth_ref.csv"), "query,ref\n0,0\n2,1\n");
}

// Item 2: a failed import leaves nothing behind, and fails before copying.
TEST(RealData, FailedImportLeavesNothingBehind) {
  TempDir tmp;
  const fs::path src = WriteFolders(tmp.path() / "src", 4, 64, 48);
  const fs::path out_dir = tmp.path() / "out";
  fs::create_directories(out_dir);
  const std::string out = Q(out_dir / "ds");
  // Neither --gt nor --gt-same-index: refused up front.
  auto r = RunJanus("-q import images " + Q(src) + " -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--gt-same-index"));
  EXPECT_TRUE(fs::is_empty(out_dir)) << Listing(out_dir).front();
  // A ground-truth row naming an image that does not exist.
  WriteFileAtomic(tmp.path() / "gt.csv", "query,ref\n0,0\n1,0000009.jpg\n");
  r = RunJanus("-q import images " + Q(src) + " -o " + out + " --gt " + Q(tmp.path() / "gt.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("gt.csv:3"));
  EXPECT_TRUE(fs::is_empty(out_dir)) << Listing(out_dir).front();
  // An unreadable image in the middle of the copy: no dataset.yaml, no images, no temp folder.
  WriteFileAtomic(src / "query/0000002.jpg", "not a jpeg");
  r = RunJanus("-q import images " + Q(src) + " -o " + out + " --gt-same-index");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("0000002.jpg"));
  EXPECT_TRUE(fs::is_empty(out_dir)) << Listing(out_dir).front();
  // An existing non-empty output is refused and left as it was.
  WriteFileAtomic(out_dir / "ds/keep.txt", "mine");
  cv::imwrite((src / "query/0000002.jpg").string(), Scene(7, 64, 48));
  r = RunJanus("-q import images " + Q(src) + " -o " + out + " --gt-same-index");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("not an empty folder"));
  EXPECT_EQ(Listing(out_dir), (std::vector<std::string>{"ds", "ds/keep.txt"}));
  // And a good import into an empty folder works.
  fs::remove_all(out_dir / "ds");
  fs::create_directories(out_dir / "ds");
  r = RunJanus("-q import images " + Q(src) + " -o " + out + " --gt-same-index");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out_dir / "ds/dataset.yaml"));
  EXPECT_EQ(ReadFile(out_dir / "ds/query/source_files.txt"), "0000000.jpg\n0000001.jpg\n0000002.jpg\n0000003.jpg\n");
}

// A small imported dataset, features extracted (C = 32) and matched with `matcher`.
struct Imported {
  TempDir tmp;
  fs::path ds;
  Imported(int n = 6, const std::string& size = "") {
    const fs::path src = WriteFolders(tmp.path() / "src", n, 160, 128);
    ds = tmp.path() / "ds";
    const auto r = RunJanus("-q import images " + Q(src) + " -o " + Q(ds) + " --gt-same-index" +
                            (size.empty() ? "" : " --size " + size));
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  testing_util::CommandResult Match(const std::string& extra, const std::string& out = "m/matches.csv",
                                    int clusters = 4) const {
    return RunJanus("-q match " + Q(ds) + " --ref-traverse ref --query-traverse query --channels 32 --vlad-clusters " +
                    std::to_string(clusters) + " --top-n 3 --seq-len 1 -o " + Q(ds / out) + " " + extra);
  }
};

// Item 3: with CSV ground truth there are no radius metrics; recall@1 is the matcher's and
// recall@N the retrieval's, each named so, in stdout and metrics.csv.
TEST(RealData, EvaluateNamesWhatItMeasures) {
  Imported im;
  auto r = im.Match("");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunJanus("-q evaluate " + Q(im.ds / "m/matches.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("matcher recall@1"));
  EXPECT_THAT(r.out, HasSubstr("retrieval recall@1"));
  EXPECT_THAT(r.out, Not(HasSubstr("recall@0m")));
  EXPECT_THAT(r.out, Not(HasSubstr(" m:")));
  const std::string metrics = ReadFile(im.ds / "m/metrics.csv");
  EXPECT_THAT(metrics, Not(HasSubstr("recall_at_radius_m")));
  EXPECT_THAT(metrics, HasSubstr("matcher_recall_at_1,,"));
  EXPECT_THAT(metrics, HasSubstr("retrieval_recall_at_n,1,"));
  EXPECT_THAT(metrics, HasSubstr("retrieval_recall_at_n,5,"));
}

// Item 4: --help lists the matchers with what they need; the old name still works.
TEST(RealData, MatchHelpListsMatchersAndOldNameWorks) {
  const auto help = RunJanus("match --help");
  ASSERT_EQ(help.exit_code, 0);
  for (const char* m : {"seq2single", "vlad_top1", "lostx", "lostx_no_layout", "seq2single+layout", "netvlad_top1"})
    EXPECT_THAT(help.out, HasSubstr(std::string("  ") + m + ":")) << m;
  EXPECT_THAT(help.out, HasSubstr("needs label maps"));
  EXPECT_THAT(help.out, HasSubstr("old name of vlad_top1"));
  Imported im;
  const auto r = im.Match("--matcher netvlad_top1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(im.ds / "m/matches.yaml"), HasSubstr("matcher: vlad_top1"));
}

// Item 5: what is recorded and refused up front.
TEST(RealData, CapabilitiesAreCheckedUpFront) {
  Imported im;
  // lostx needs labels: refused before any feature is extracted.
  auto r = im.Match("--matcher lostx");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("needs label maps"));
  EXPECT_THAT(r.err, HasSubstr("seq2single+layout"));  // what would work instead
  EXPECT_FALSE(fs::exists(im.ds / "cache")) << "work was done before the check";
  // seq2single+layout needs no labels: it runs on imported images.
  r = im.Match("--matcher seq2single+layout");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // No depth anywhere: d is not recorded as 20.
  const std::string yaml = ReadFile(im.ds / "m/matches.yaml");
  EXPECT_THAT(yaml, HasSubstr("d=inf"));
  EXPECT_THAT(yaml, Not(HasSubstr("d=20")));
  // --gt positions on an import: says there are no poses, and what to use.
  r = RunJanus("-q evaluate " + Q(im.ds / "m/matches.csv") + " --gt positions");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("has none"));
  EXPECT_THAT(r.err, HasSubstr("--gt csv"));
  EXPECT_THAT(r.err, Not(HasSubstr("cannot open")));
}

// Item 5: --no-depth on a dataset that has depth records d = inf, not the default 20.
TEST(RealData, NoDepthIsRecorded) {
  TempDir tmp;
  DatasetWriter w(tmp.path() / "ds");
  DatasetInfo info;
  info.traverses = {"a", "b"};
  w.WriteInfo(info);
  for (const std::string t : {"a", "b"}) {
    const Camera camera = Camera::FromHorizontalFov(160, 128, 90);
    testing_util::WriteFrontTraverse(w, t, 4, &camera);
    for (int f = 0; f < 4; ++f) {
      w.WriteRgb(t, "front", f, Scene(f, 160, 128));
      w.WriteDepth(t, "front", f, cv::Mat(128, 160, CV_32FC1, cv::Scalar(5)));
    }
  }
  const std::string base = "-q match " + Q(tmp.path() / "ds") +
                           " --ref-traverse a --query-traverse b --channels 32 --vlad-clusters 4 --top-n 2 --seq-len 1 -o ";
  auto r = RunJanus(base + Q(tmp.path() / "d/matches.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(tmp.path() / "d/matches.yaml"), HasSubstr("d=20"));
  r = RunJanus(base + Q(tmp.path() / "n/matches.csv") + " --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string yaml = ReadFile(tmp.path() / "n/matches.yaml");
  EXPECT_THAT(yaml, HasSubstr("d=inf"));
  EXPECT_THAT(yaml, HasSubstr("--no-depth"));
}

// Item 6: tiny images are imported at a useful size by default, and a tiny grid is warned of.
TEST(RealData, TinyImages) {
  TempDir tmp;
  const fs::path src = WriteFolders(tmp.path() / "nordland", 4, 64, 32, ".png");
  auto r = RunJanus("-q import images " + Q(src) + " -o " + Q(tmp.path() / "default") + " --gt-same-index");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MountedCamera cam = Dataset::Open(tmp.path() / "default").ReadCalib("ref", "front");
  EXPECT_EQ(cam.camera.width, 320);
  EXPECT_EQ(cam.camera.height, 160);
  // At their native 64x32 the grid is 2x4: extract and match say so.
  r = RunJanus("-q import images " + Q(src) + " -o " + Q(tmp.path() / "native") + " --gt-same-index --size 64x32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("grid is only 2x4"));
  r = RunJanus("-q extract " + Q(tmp.path() / "native") + " --channels 32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("feature grid is only 2x4"));
  r = RunJanus("-q match " + Q(tmp.path() / "native") + " --ref-traverse ref --query-traverse query --channels 32 "
               "--vlad-clusters 4 --top-n 2 --seq-len 1 -o " + Q(tmp.path() / "m/matches.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("feature grid is only 2x4"));
  EXPECT_THAT(r.err, HasSubstr("--size"));
  EXPECT_THAT(ReadFile(tmp.path() / "m/matches.yaml"), HasSubstr("warnings:"));
  // The default size gives 10x20: no warning.
  r = RunJanus("-q extract " + Q(tmp.path() / "default") + " --channels 32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("10x20x32"));
  EXPECT_THAT(r.err, Not(HasSubstr("feature grid is only")));
}

// Item 7: the VLAD codebook is learnt once per (reference features, VLAD options) and reused.
TEST(RealData, VladCodebookIsCached) {
  Imported im;
  auto r = im.Match("", "1/matches.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(im.ds / "1/matches.yaml"), HasSubstr("vlad_codebook_cache: built"));
  ASSERT_TRUE(fs::is_directory(im.ds / "cache/stages/vlad"));
  r = im.Match("", "2/matches.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(im.ds / "2/matches.yaml"), HasSubstr("vlad_codebook_cache: hit"));
  EXPECT_EQ(ReadFile(im.ds / "1/matches.csv"), ReadFile(im.ds / "2/matches.csv"));
  // Other VLAD options: another codebook.
  r = im.Match("", "3/matches.csv", /*clusters=*/3);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(im.ds / "3/matches.yaml"), HasSubstr("vlad_codebook_cache: built"));
  // Re-extracted features invalidate the codebook.
  r = RunJanus("-q extract " + Q(im.ds) + " --channels 32 --traverse ref --overwrite");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = im.Match("", "4/matches.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(ReadFile(im.ds / "4/matches.yaml"), HasSubstr("vlad_codebook_cache: built"));
}

// The worked example of docs/dataset_format.md on the real Gardens Point pairs.
TEST(RealData, GardensPointWorkedExample) {
  const auto shared = testing_util::SharedDir();
  if (shared.empty() || !fs::exists(shared / "data/gardens_point_10"))
    GTEST_SKIP() << "../shared/data/gardens_point_10 is absent: the worked example is not run";
  TempDir tmp;
  // VPR-Bench-style ground truth with 0-based indices.
  std::string gt = "query,ref\n";
  for (int i = 0; i < 10; ++i) gt += std::to_string(i) + "," + std::to_string(i) + "\n";
  WriteFileAtomic(tmp.path() / "gt.csv", gt);
  const fs::path ds = tmp.path() / "gp";
  auto r = RunJanus("-q import images " + Q(shared / "data/gardens_point_10") + " --gt " + Q(tmp.path() / "gt.csv") +
                    " -o " + Q(ds));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunJanus("-q match " + Q(ds) + " --ref-traverse ref --query-traverse query --channels 64 --seq-len 1 "
               "--vlad-clusters 8 -o " + Q(ds / "m/matches.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunJanus("-q evaluate " + Q(ds / "m/matches.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ground_truth_ref.csv (listed references: no radius)"));
  const std::string metrics = ReadFile(ds / "m/metrics.csv");
  EXPECT_THAT(metrics, HasSubstr("num_queries,,10"));
  EXPECT_THAT(metrics, HasSubstr("retrieval_recall_at_n,20,1\n"));  // 10 references: top-20 holds all
}

}  // namespace
}  // namespace janus
