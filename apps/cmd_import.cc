// janus import: Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout
// (docs/dataset_format.md, "Importing").
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "analysis/ground_truth.h"
#include "apps/commands.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/progress.h"
#include "matcher/pipeline.h"
#include "core/safe_path.h"

namespace fs = std::filesystem;

namespace janus::apps {

namespace {

bool IsImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" || e == ".ppm";
}

// Images of a folder, ordered numerically by stem when every stem is a number, else by name.
std::vector<fs::path> ListImages(const fs::path& dir) {
  if (!fs::is_directory(dir)) JANUS_INPUT_ERROR(dir.string() << ": folder does not exist");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && IsImage(e.path())) files.push_back(e.path());
  if (files.empty()) JANUS_INPUT_ERROR(dir.string() << ": no images");
  const bool numeric = std::all_of(files.begin(), files.end(), [](const fs::path& p) {
    const std::string s = p.stem().string();
    return !s.empty() && std::all_of(s.begin(), s.end(), ::isdigit);
  });
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    if (numeric) return std::stol(a.stem().string()) < std::stol(b.stem().string());
    return a.filename() < b.filename();
  });
  return files;
}

MountedCamera DefaultCamera(const std::string& name, int w, int h, double hfov_deg, bool rear) {
  MountedCamera mc;
  mc.name = name;
  mc.camera = Camera::FromHorizontalFov(w, h, hfov_deg);
  // camera (x right, y down, z forward) from vehicle (x forward, y left, z up).
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  if (rear) R = R * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  mc.camera_from_vehicle.rotation = Eigen::Quaterniond(R);
  return mc;
}

// Builds a dataset folder atomically: `build(tmp)` writes into a temporary folder next to
// `out`, which is renamed to `out` at the end; on any error the temporary folder is removed
// and `out` is untouched. `out` must not exist or be an empty folder (checked first).
void BuildAtomically(const fs::path& out, const std::function<void(const fs::path&)>& build) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    JANUS_INPUT_ERROR(out.string() << ": output exists and is not an empty folder (remove it or choose another -o)");
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  fs::create_directories(parent);
  const fs::path tmp = parent / ("." + out.filename().string() + ".tmp." + std::to_string(::getpid()));
  fs::remove_all(tmp);
  try {
    fs::create_directories(tmp);
    build(tmp);
    if (fs::exists(out)) fs::remove(out);  // the empty folder
    fs::rename(tmp, out);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

// Smallest width `janus import images` gives images by default (aspect kept): the builtin
// features' working width, so small images (Nordland's 64x32) get a useful stride-16 grid
// (20 columns instead of 4) rather than being upsampled inside the extractor with a tiny grid.
constexpr int kMinDefaultImportWidth = 320;

cv::Size DefaultImportSize(cv::Size first) {
  if (first.width >= kMinDefaultImportWidth) return first;
  const double s = static_cast<double>(kMinDefaultImportWidth) / first.width;
  return {kMinDefaultImportWidth, std::max(1, static_cast<int>(std::lround(first.height * s)))};
}

FrameNames NamesOf(const std::vector<fs::path>& files) {
  FrameNames n;
  n.num_frames = static_cast<int>(files.size());
  for (const auto& f : files) n.files.push_back(f.filename().string());
  return n;
}

void ImportImages(const fs::path& src, const fs::path& out, const std::string& gt_csv,
                  bool same_index, const std::string& size) {
  // Everything that can be wrong with the arguments and the ground truth is checked before
  // a single image is copied.
  if (same_index && !gt_csv.empty())
    JANUS_INPUT_ERROR("janus import images: give one of --gt FILE and --gt-same-index, not both");
  if (!same_index && gt_csv.empty())
    JANUS_INPUT_ERROR("janus import images: give --gt FILE (query,ref[,ref...] rows) or --gt-same-index");
  cv::Size target;
  if (!size.empty()) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0 ||
        w > kMaxImageSide || h > kMaxImageSide)
      JANUS_INPUT_ERROR("--size '" << size << "': expected WxH with positive integers up to "
                        << kMaxImageSide << ", e.g. 640x480");
    target = {w, h};
  }
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    JANUS_INPUT_ERROR(out.string() << ": output exists and is not an empty folder (remove it or choose another -o)");
  const auto ref = ListImages(src / "ref"), query = ListImages(src / "query");
  GroundTruth gt;
  gt.correct.assign(query.size(), {});
  if (same_index) {
    if (query.size() > ref.size())
      JANUS_INPUT_ERROR((src / "query").string() << ": --gt-same-index with " << query.size()
                                                 << " queries but only " << ref.size() << " references in "
                                                 << (src / "ref").string());
    for (size_t q = 0; q < query.size(); ++q) gt.correct[q] = {static_cast<int>(q)};
  } else {
    if (!fs::is_regular_file(gt_csv)) JANUS_INPUT_ERROR(gt_csv << ": cannot open (--gt)");
    gt = ReadGroundTruthCsv(gt_csv, NamesOf(query), NamesOf(ref));
  }
  const cv::Size first = ReadImage(ref[0], cv::IMREAD_COLOR).size();
  if (size.empty()) target = DefaultImportSize(first);
  if ((target.height / 16) * (target.width / 16) < kMinGridCells)
    JANUS_LOG_WARN("import: at {}x{} a stride-16 feature grid is only {}x{} cells (< {}): keypoints and VLAD "
                   "will have few locations; a larger --size gives a finer grid",
                   target.width, target.height, target.height / 16, target.width / 16, kMinGridCells);
  if (target != first && size.empty())
    JANUS_LOG_INFO("import: {}x{} images resized to {}x{} (default: at least {} px wide; --size WxH to choose)",
                   first.width, first.height, target.width, target.height, kMinDefaultImportWidth);
  BuildAtomically(out, [&](const fs::path& tmp) {
    DatasetWriter w(tmp);
    DatasetInfo info;
    info.name = src.filename().string().empty() ? src.parent_path().filename().string() : src.filename().string();
    info.generator = "janus import images";
    info.traverses = {"ref", "query"};
    const std::map<std::string, std::vector<fs::path>> sides = {{"ref", ref}, {"query", query}};
    for (const auto& [name, files] : sides) {
      TraverseInfo t;
      t.name = name;
      t.condition = "unknown";
      t.direction = "unknown";
      t.num_frames = static_cast<int>(files.size());
      t.cameras = {"front"};
      t.extra["source"] = (src / name).string();
      w.WriteTraverse(t);
      w.WriteCalib(name, DefaultCamera("front", target.width, target.height, 60, false));
      Progress progress("import " + name, static_cast<long>(files.size()));
      std::string names;
      for (size_t f = 0; f < files.size(); ++f) {
        cv::Mat img = ReadImage(files[f], cv::IMREAD_COLOR);
        if (img.size() != target)
          cv::resize(img, img, target, 0, 0, img.cols > target.width ? cv::INTER_AREA : cv::INTER_LINEAR);
        w.WriteRgb(name, "front", static_cast<int>(f), img);
        names += files[f].filename().string() + "\n";
        progress.Tick();
      }
      WriteFileAtomic(SourceFilesPath(tmp, name), names);
    }
    w.WriteInfo(info);
    WriteGroundTruthCsv(GroundTruthCsvPath(Dataset::Open(tmp), "ref", "query"), gt);
  });
  std::cout << "imported " << ref.size() << " reference and " << query.size() << " query images ("
            << target.width << "x" << target.height << ") -> " << out.string() << "\n";
}

std::vector<double> ReadNumbers(const fs::path& p) {
  std::istringstream in(ReadFile(p));
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    for (char& c : tok)
      if (c == ',') c = ' ';
    std::istringstream t(tok);
    double x;
    while (t >> x) v.push_back(x);
  }
  return v;
}

// First channel of the file (OpenCV gives BGR(A): the file's first channel is index 2).
cv::Mat FirstChannel(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat c;
  cv::extractChannel(m, c, m.channels() >= 3 ? 2 : 0);
  return c;
}

// Writes the dataset of a SYNTHIA-SEQS folder into `out`; returns a one-line summary.
std::string WriteSynthia(const fs::path& src, const fs::path& out, const std::string& side) {
  const std::map<std::string, std::string> cams = {{"front", "Omni_F"}, {"rear", "Omni_B"}};
  const fs::path rgb_f = src / "RGB" / side / "Omni_F";
  const auto frames = ListImages(rgb_f);
  const auto intr = ReadNumbers(src / "CameraParams" / "intrinsics.txt");
  if (intr.size() < 3)
    JANUS_INPUT_ERROR((src / "CameraParams" / "intrinsics.txt").string() << ": expected focal, cx, cy");
  const cv::Mat first = ReadImage(frames[0], cv::IMREAD_COLOR);
  const int W = first.cols, H = first.rows;
  DatasetWriter w(out);
  const std::string tname = "traverse";
  TraverseInfo t;
  t.name = tname;
  t.condition = SanitizeName(src.filename().string());  // a name: safe characters only
  t.direction = "forward";
  t.num_frames = static_cast<int>(frames.size());
  t.extra["source"] = src.string();
  std::vector<FramePose> poses;
  for (const auto& [cam, folder] : cams) {
    if (!fs::is_directory(src / "RGB" / side / folder)) continue;
    t.cameras.push_back(cam);
    MountedCamera mc = DefaultCamera(cam, W, H, 90, cam == "rear");
    mc.camera.K << intr[0], 0, intr[1], 0, intr[0], intr[2], 0, 0, 1;
    w.WriteCalib(tname, mc);
    Progress progress("import synthia " + cam, static_cast<long>(frames.size()));
    for (size_t f = 0; f < frames.size(); ++f) {
      const std::string file = frames[f].filename().string();
      const cv::Mat rgb = ReadImage(src / "RGB" / side / folder / file, cv::IMREAD_COLOR);
      if (rgb.cols != W || rgb.rows != H)
        JANUS_INPUT_ERROR((src / "RGB" / side / folder / file).string() << ": size differs from frame 0");
      w.WriteRgb(tname, cam, static_cast<int>(f), rgb);
      const fs::path dpath = src / "Depth" / side / folder / file;
      if (fs::exists(dpath)) {
        cv::Mat d = FirstChannel(ReadImage(dpath, cv::IMREAD_UNCHANGED));
        if (d.depth() != CV_16U) JANUS_INPUT_ERROR(dpath.string() << ": depth must be a 16-bit PNG (centimetres)");
        if (d.cols != W || d.rows != H)
          JANUS_INPUT_ERROR(dpath.string() << ": depth map is " << d.cols << "x" << d.rows << ", RGB is " << W << "x" << H);
        cv::Mat m;
        d.convertTo(m, CV_32F, 0.01);
        w.WriteDepth(tname, cam, static_cast<int>(f), m);
      }
      const fs::path lpath = src / "GT" / "LABELS" / side / folder / file;
      if (fs::exists(lpath)) {
        cv::Mat l = FirstChannel(ReadImage(lpath, cv::IMREAD_UNCHANGED));
        cv::Mat l8;
        l.convertTo(l8, CV_8U);
        w.WriteLabels(tname, cam, static_cast<int>(f), l8);
      }
      if (cam == "front") {
        const fs::path ppath = src / "CameraParams" / side / folder / (frames[f].stem().string() + ".txt");
        const auto m = ReadNumbers(ppath);
        if (m.size() != 16) JANUS_INPUT_ERROR(ppath.string() << ": expected 16 numbers (4x4 column-major world_from_camera)");
        // SYNTHIA: column-major 4x4, y up. janus: z up: (x, y, z) = (x_s, z_s, y_s).
        const Eigen::Vector3d p_s(m[12], m[13], m[14]);
        const Eigen::Vector3d fwd_s(m[8], m[9], m[10]);  // camera z axis in world
        FramePose fp;
        fp.frame = static_cast<int>(f);
        fp.t = static_cast<double>(f);
        const Eigen::Vector3d p(p_s.x(), p_s.z(), 0);
        fp.world_from_vehicle = VehiclePose(p, std::atan2(fwd_s.z(), fwd_s.x()));
        fp.gps = p.head<2>();
        fp.distance_m = poses.empty() ? 0 : poses.back().distance_m + (p - poses.back().world_from_vehicle.translation).norm();
        poses.push_back(fp);
      }
      progress.Tick();
    }
  }
  w.WriteTraverse(t);
  w.WritePoses(tname, poses);
  DatasetInfo info;
  info.name = src.filename().string();
  info.generator = "janus import synthia";
  info.traverses = {tname};
  w.WriteInfo(info);
  return "imported SYNTHIA " + std::to_string(frames.size()) + " frames (" +
         std::to_string(t.cameras.size()) + " cameras)";
}

void ImportSynthia(const fs::path& src, const fs::path& out, const std::string& side) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    JANUS_INPUT_ERROR(out.string() << ": output exists and is not an empty folder (remove it or choose another -o)");
  std::string summary;
  BuildAtomically(out, [&](const fs::path& tmp) { summary = WriteSynthia(src, tmp, side); });
  std::cout << summary << " -> " << out.string() << "\n";
}

}  // namespace

void RegisterImport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("import", "Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout");
  cmd->require_subcommand(1);
  {
    CLI::App* c = cmd->add_subcommand("images", "Image folders SRC/ref and SRC/query (VPR-Bench layout), no depth");
    auto src = std::make_shared<std::string>(), out = std::make_shared<std::string>(),
         gt = std::make_shared<std::string>(), size = std::make_shared<std::string>();
    auto same = std::make_shared<bool>(false);
    c->add_option("source", *src, "Folder with ref/ and query/")->required();
    c->add_option("-o,--output", *out, "Dataset folder to write")->required();
    c->add_option("--gt", *gt,
                  "Ground-truth CSV: query,ref[,ref...] rows; a field of digits is a 0-based frame index "
                  "in the sorted order (0, 12), anything else a file name or stem (0000012.jpg, img12)");
    c->add_flag("--gt-same-index", *same, "Query i is the place of reference i");
    c->add_option("--size", *size,
                  "Resize every image to WxH (default: the first reference image's size, enlarged to at "
                  "least 320 px wide, aspect kept; the stride-16 feature grid is H/16 x W/16 of this)");
    c->callback([=] { ImportImages(*src, *out, *gt, *same, *size); });
  }
  {
    CLI::App* c = cmd->add_subcommand("synthia", "A SYNTHIA-SEQS sequence folder (RGB, Depth, GT/LABELS, CameraParams)");
    auto src = std::make_shared<std::string>(), out = std::make_shared<std::string>(),
         side = std::make_shared<std::string>("Stereo_Left");
    c->add_option("source", *src, "SYNTHIA-SEQS-xx-YYYY folder")->required();
    c->add_option("-o,--output", *out, "Dataset folder to write")->required();
    c->add_option("--side", *side, "Stereo_Left (default) or Stereo_Right");
    c->callback([=] { ImportSynthia(*src, *out, *side); });
  }
}

}  // namespace janus::apps
