// A hostile dataset: names that escape the root, symlinks
// out of it, FIFOs, frames of the wrong size, label 255, short poses.csv, huge PNG
// headers, and temporaries left by killed runs.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/safe_path.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::TempDir;
using ::testing::HasSubstr;

// A one-traverse, one-camera, two-frame 16 x 12 dataset at `root`.
void WriteTiny(const fs::path& root) {
  testing_util::WriteDatasetHeader(root, "t0", 2, "tiny", "overcast_summer");
  DatasetWriter w(root);
  std::vector<FramePose> poses(2);
  poses[1].frame = 1;
  w.WritePoses("t0", poses);
  MountedCamera cam;
  cam.name = "front";
  cam.camera = Camera::FromHorizontalFov(16, 12, 65.0);
  w.WriteCalib("t0", cam);
  for (int f = 0; f < 2; ++f) {
    w.WriteRgb("t0", "front", f, cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
    w.WriteDepth("t0", "front", f, cv::Mat(12, 16, CV_32FC1, cv::Scalar(5)));
    w.WriteLabels("t0", "front", f, cv::Mat(12, 16, CV_8UC1, cv::Scalar(3)));
  }
}

std::string ErrorOf(const std::function<void()>& f) { return testing_util::InputErrorOf(f); }

// Writes fuzz/corpus/image/<seed> as the file `to`, without its first byte (which selects
// the fuzz target's reader): a regression input of fuzz/image as the reader meets it.
void WriteImageRegressionSeed(const std::string& seed, const fs::path& to) {
  WriteFileAtomic(to, ReadFile(testing_util::SourceDir() / "fuzz/corpus/image" / seed).substr(1));
}

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::string s = ReadFile(file);
  const size_t p = s.find(from);
  ASSERT_NE(p, std::string::npos) << from;
  s.replace(p, from.size(), to);
  WriteFileAtomic(file, s);
}

TEST(DatasetHostile, TheTinyDatasetReads) {
  TempDir tmp;
  WriteTiny(tmp.path());
  const Dataset d = Dataset::Open(tmp.path());
  EXPECT_EQ(d.ReadPoses("t0").size(), 2u);
  EXPECT_EQ(d.ReadRgb("t0", "front", 1).cols, 16);
  EXPECT_EQ(d.ReadDepth("t0", "front", 1).rows, 12);
  EXPECT_EQ(d.ReadLabels("t0", "front", 1).at<uint8_t>(0, 0), 3);
}

TEST(DatasetHostile, SafeNames) {
  for (const char* ok : {"t0", "q_night", "overcast_summer_to_night_0.5", "front", "a+b", "A-1"})
    EXPECT_TRUE(IsSafeName(ok)) << ok;
  for (const char* bad : {"", ".", "..", "../x", "/abs", "a/b", ".hidden", "-rf", "a b",
                          "x`id`", "a\nb", "a$b", "a;b", "a'b", "a\"b"})
    EXPECT_FALSE(IsSafeName(bad)) << bad;
  EXPECT_FALSE(IsSafeName(std::string(129, 'a')));
  EXPECT_EQ(SanitizeName("my dir/../x"), "my_dir_.._x");
  EXPECT_EQ(SanitizeName("..."), "unnamed");
}

TEST(DatasetHostile, TraverseNamesThatEscapeTheRootAreRefused) {
  for (const std::string bad : {"/tmp/evil", "..", "../up", "a/b"}) {
    TempDir tmp;
    WriteTiny(tmp.path());
    Replace(tmp.path() / "dataset.yaml", "- t0", "- t0\n  - \"" + bad + "\"");
    EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()); }),
                HasSubstr("is not a safe name. Violated constraint"))
        << bad;
  }
}

TEST(DatasetHostile, CameraAndConditionNamesAreChecked) {
  TempDir tmp;
  WriteTiny(tmp.path());
  Replace(tmp.path() / "t0/traverse.yaml", "[front]", "[front, /etc]");
  EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()).ReadTraverse("t0"); }),
              HasSubstr("camera name '/etc' is not a safe name"));
  WriteTiny(tmp.path());
  Replace(tmp.path() / "t0/traverse.yaml", "condition: overcast_summer",
          "condition: \"overcast_summer`id>FILE`_0.5\"");
  const std::string e = ErrorOf([&] { Dataset::Open(tmp.path()).ReadTraverse("t0"); });
  EXPECT_THAT(e, HasSubstr("traverse.yaml:1: key 'condition'"));
  EXPECT_THAT(e, HasSubstr("is not a safe name"));
}

TEST(DatasetHostile, SymlinksOutOfTheDatasetAreRefused) {
  TempDir tmp, outside;
  WriteTiny(tmp.path());
  WriteImage(outside.path() / "secret.png", cv::Mat(12, 16, CV_8UC3, cv::Scalar(9, 9, 9)));
  const fs::path frame = tmp.path() / "t0/front/rgb/000001.png";
  fs::remove(frame);
  fs::create_symlink(outside.path() / "secret.png", frame);
  const Dataset d = Dataset::Open(tmp.path());
  EXPECT_THAT(ErrorOf([&] { d.ReadRgb("t0", "front", 1); }), HasSubstr("outside"));
  // A symlinked folder too.
  fs::rename(tmp.path() / "t0/front/depth", outside.path() / "depth");
  fs::create_directory_symlink(outside.path() / "depth", tmp.path() / "t0/front/depth");
  EXPECT_THAT(ErrorOf([&] { d.ReadDepth("t0", "front", 0); }), HasSubstr("outside"));
  // A symlink that stays inside is fine.
  fs::remove(frame);
  fs::create_symlink(tmp.path() / "t0/front/rgb/000000.png", frame);
  EXPECT_EQ(d.ReadRgb("t0", "front", 1).cols, 16);
}

TEST(DatasetHostile, FifoInPlaceOfAFileIsRefusedNotRead) {
  TempDir tmp;
  WriteTiny(tmp.path());
  const fs::path frame = tmp.path() / "t0/front/rgb/000001.png";
  fs::remove(frame);
  ASSERT_EQ(::mkfifo(frame.c_str(), 0600), 0);
  const Dataset d = Dataset::Open(tmp.path());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf([&] { d.ReadRgb("t0", "front", 1); }), HasSubstr("is a FIFO"));
  fs::remove(tmp.path() / "t0/poses.csv");
  ASSERT_EQ(::mkfifo((tmp.path() / "t0/poses.csv").c_str(), 0600), 0);
  EXPECT_THAT(ErrorOf([&] { d.ReadPoses("t0"); }), HasSubstr("is a FIFO"));
  EXPECT_THAT(ErrorOf([&] { ReadFile("/dev/zero"); }), HasSubstr("is a device"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(DatasetHostile, FramesOfTheWrongSizeAreRefused) {
  TempDir tmp;
  WriteTiny(tmp.path());
  DatasetWriter w(tmp.path());
  w.WriteRgb("t0", "front", 1, cv::Mat(13, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
  w.WriteDepth("t0", "front", 1, cv::Mat(12, 17, CV_32FC1, cv::Scalar(5)));
  w.WriteLabels("t0", "front", 1, cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
  const Dataset d = Dataset::Open(tmp.path());
  EXPECT_THAT(ErrorOf([&] { d.ReadRgb("t0", "front", 1); }),
              HasSubstr("frame is 16x13 (W x H), expected 16x12 (calib.yaml)"));
  EXPECT_THAT(ErrorOf([&] { d.ReadDepth("t0", "front", 1); }), HasSubstr("frame is 17x12"));
  EXPECT_THAT(ErrorOf([&] { d.ReadLabels("t0", "front", 1); }), HasSubstr("frame is 2x2"));
}

TEST(DatasetHostile, LabelClass255IsRefused) {
  TempDir tmp;
  WriteTiny(tmp.path());
  cv::Mat l(12, 16, CV_8UC1, cv::Scalar(3));
  l.at<uint8_t>(4, 5) = 255;
  DatasetWriter(tmp.path()).WriteLabels("t0", "front", 0, l);
  EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()).ReadLabels("t0", "front", 0); }),
              HasSubstr("class id 255 at pixel (5, 4)"));
}

TEST(DatasetHostile, PosesMustHaveOneRowPerFrame) {
  TempDir tmp;
  WriteTiny(tmp.path());
  Replace(tmp.path() / "t0/traverse.yaml", "num_frames: 2", "num_frames: 3");
  EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()).ReadPoses("t0"); }),
              HasSubstr("2 rows, but"));
}

// Found by fuzz/dataset under UBSan (session 11): a poses.csv frame number beyond int's range
// (1.1e125) was converted to int before the order check (undefined behaviour); a fraction
// such as 1.5 was truncated to 1 and accepted. Both are out of order now, named by line.
TEST(DatasetHostile, PoseFrameNumbersBeyondIntOrFractionalAreOutOfOrder) {
  const std::string header = "frame,t,distance_m,x,y,z,qw,qx,qy,qz,gps_x,gps_y\n";
  const std::string row0 = "0,0,0,0,0,0,1,0,0,0,0,0\n";
  for (const std::string& bad : {std::string(125, '1') + "0", std::string("1.5"), std::string("-1")}) {
    TempDir tmp;
    WriteTiny(tmp.path());
    WriteFileAtomic(tmp.path() / "t0/poses.csv", header + row0 + bad + ",1,5,5,0,0,1,0,0,0,5,0\n");
    EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()).ReadPoses("t0"); }),
                HasSubstr("poses.csv:3: frame " + bad + " out of order (expected 1)"))
        << bad;
  }
  // The fuzz input itself (its first byte selects poses.csv in the target).
  const std::string seed =
      ReadFile(testing_util::SourceDir() / "fuzz/corpus/dataset/regression-poses-frame-beyond-int.seed");
  TempDir tmp;
  WriteTiny(tmp.path());
  WriteFileAtomic(tmp.path() / "t0/poses.csv", seed.substr(1));
  EXPECT_THAT(ErrorOf([&] { Dataset::Open(tmp.path()).ReadPoses("t0"); }), HasSubstr("out of order (expected 0)"));
}

TEST(DatasetHostile, HugePngHeaderIsRefusedBeforeDecoding) {
  TempDir tmp;
  WriteImage(tmp.path() / "a.png", cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
  std::string png = ReadFile(tmp.path() / "a.png");
  const unsigned char side[4] = {0x00, 0x00, 0xea, 0x60};  // 60000
  png.replace(16, 4, reinterpret_cast<const char*>(side), 4);
  png.replace(20, 4, reinterpret_cast<const char*>(side), 4);
  WriteFileAtomic(tmp.path() / "huge.png", png);
  EXPECT_THAT(ErrorOf([&] { ReadImage(tmp.path() / "huge.png", cv::IMREAD_COLOR); }),
              HasSubstr("PNG header says 60000x60000"));
  EXPECT_EQ(ReadImage(tmp.path() / "a.png", cv::IMREAD_COLOR).cols, 16);
}

// A pid that is not running: a child that has exited and been reaped.
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(DatasetHostile, StaleTemporariesOfKilledRunsAreCleanedByTheNextWrite) {
  TempDir tmp;
  const pid_t dead = DeadPid();
  const auto old = fs::file_time_type::clock::now() - std::chrono::hours(1);
  const fs::path stale_file = tmp.path() / (".a.png.tmp." + std::to_string(dead) + ".3.png");
  const fs::path stale_dir = tmp.path() / (".entry.tmp." + std::to_string(dead) + ".0");
  const fs::path stale_gp = tmp.path() / (".janus_gnuplot.tmp." + std::to_string(dead) + ".Ab12Cd");
  const fs::path live = tmp.path() / (".b.png.tmp." + std::to_string(::getppid()) + ".0.png");
  const fs::path fresh = tmp.path() / (".c.png.tmp." + std::to_string(dead) + ".1.png");
  const fs::path other = tmp.path() / ".not_ours.tmp";
  // Plain writes: the first WriteFileAtomic into the folder is the one that cleans it.
  for (const auto& p : {stale_file, stale_gp, live, fresh, other}) std::ofstream(p) << "x";
  fs::create_directories(stale_dir / "inner");
  for (const auto& p : {stale_file, stale_dir, stale_gp, live, other}) fs::last_write_time(p, old);
  WriteFileAtomic(tmp.path() / "result.csv", "a\n");
  EXPECT_FALSE(fs::exists(stale_file));
  EXPECT_FALSE(fs::exists(stale_dir));
  EXPECT_FALSE(fs::exists(stale_gp));
  EXPECT_TRUE(fs::exists(live));   // its process still runs
  EXPECT_TRUE(fs::exists(fresh));  // modified within the last minute
  EXPECT_TRUE(fs::exists(other));  // not a janus temporary
  EXPECT_TRUE(fs::exists(tmp.path() / "result.csv"));
}

// Found by fuzz/image (libFuzzer, 2026-12-15): an EXR header whose attribute declares a
// huge size made OpenEXR allocate and clear it inside Imf::InputFile (libFuzzer timeout).
// Regression: refused from the header walk, fast.
TEST(DatasetHostile, ExrAttributeLargerThanTheFileIsRefused) {
  TempDir tmp;
  WriteImageRegressionSeed("regression-exr-huge-attribute.seed", tmp.path() / "d.exr");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf([&] { ReadDepthExr(tmp.path() / "d.exr"); }),
              HasSubstr("Violated constraint: within the file"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  // A valid EXR still reads.
  WriteDepthExr(tmp.path() / "ok.exr", cv::Mat(3, 4, CV_32FC1, cv::Scalar(2)));
  EXPECT_EQ(ReadDepthExr(tmp.path() / "ok.exr").cols, 4);
}

// Found by fuzz/image (second campaign): a 'compression' attribute declaring 36 bytes.
// OpenEXR reads one byte for it and parses on from inside the value, into an opaque
// attribute of 1.6 GB it allocated (a 12 s timeout under ASan); the header walk skipped
// the 36 bytes and saw a well-formed header. Fixed-size types must declare their size.
TEST(DatasetHostile, ExrFixedSizeAttributeOfAnotherSizeIsRefused) {
  TempDir tmp;
  WriteImageRegressionSeed("regression-exr-compression-size.seed", tmp.path() / "d.exr");
  EXPECT_THAT(ErrorOf([&] { ReadDepthExr(tmp.path() / "d.exr"); }),
              HasSubstr("OpenEXR attribute 'compression' of type compression declares 36 bytes. "
                        "Violated constraint: 1 bytes"));
}

// Found by fuzz/image right after: an EXR whose attribute declares 791 MB, read as an rgb
// frame, made OpenEXR allocate it (a 14 s timeout under ASan). cv::imread
// decodes OpenEXR content whatever the file is called, past the walk of ReadDepthExr;
// ReadImage now walks an EXR's header too.
TEST(DatasetHostile, ExrContentInAnImageFrameGetsTheHeaderWalk) {
  TempDir tmp;
  WriteImageRegressionSeed("regression-exr-as-png-frame.seed", tmp.path() / "0000.png");
  EXPECT_THAT(ErrorOf([&] { ReadImage(tmp.path() / "0000.png", cv::IMREAD_COLOR); }),
              HasSubstr("0000.png: OpenEXR attribute 'compresspressiopr' declares 791609344 "
                        "bytes. Violated constraint: within the file (126 bytes)"));
}

// Found by fuzz/image under UBSan (session 10): an EXR whose data window starts at y = -9 made
// the Imf::Slice base pointer arithmetic overflow (undefined behaviour: `data - offset` with
// the offset wrapped to unsigned). ExrSliceBase computes it in modular integer arithmetic.
// The fuzz input's pixel data is corrupt (an InputError naming the file, no crash); a valid
// EXR whose data window has negative corners reads into a map the size of that window,
// every pixel in place.
TEST(DatasetHostile, ExrWithANegativeDataWindowCornerReads) {
  TempDir tmp;
  WriteImageRegressionSeed("regression-exr-negative-data-window.seed", tmp.path() / "d.exr");
  EXPECT_THAT(ErrorOf([&] { ReadDepthExr(tmp.path() / "d.exr"); }),
              HasSubstr("d.exr: cannot read OpenEXR depth"));
  {
    const int w = 8, h = 15;  // data window x -3..4, y -9..5
    Imf::Header header(Imath::Box2i({-3, -9}, {4, 5}), Imath::Box2i({-3, -9}, {4, 5}));
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    std::vector<float> pixels(w * h);
    for (int i = 0; i < w * h; ++i) pixels[i] = static_cast<float>(i);  // row-major from the corner
    Imf::OutputFile file((tmp.path() / "neg.exr").c_str(), header);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, ExrSliceBase(pixels.data(), -3, -9, w), sizeof(float), sizeof(float) * w));
    file.setFrameBuffer(fb);
    file.writePixels(h);
  }
  const cv::Mat d = ReadDepthExr(tmp.path() / "neg.exr");
  ASSERT_EQ(d.cols, 8);
  ASSERT_EQ(d.rows, 15);
  for (int r = 0; r < 15; ++r)
    for (int c = 0; c < 8; ++c) ASSERT_EQ(d.at<float>(r, c), static_cast<float>(r * 8 + c)) << r << "," << c;
  // The base: (min_x + min_y * width) floats before the data, whatever the signs.
  std::vector<float> buf(8 * 15);
  float* data = buf.data();
  auto addr = [](const void* p) { return reinterpret_cast<uintptr_t>(p); };
  EXPECT_EQ(addr(ExrSliceBase(data, 0, -9, 8)), addr(data) + 9 * 8 * sizeof(float));
  EXPECT_EQ(addr(ExrSliceBase(data, 3, 2, 8)), addr(data) - (3 + 2 * 8) * sizeof(float));
  EXPECT_EQ(addr(ExrSliceBase(data, 0, 0, 8)), addr(data));
}

}  // namespace
}  // namespace janus
