#include "importers/synthia.h"

#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/progress.h"
#include "core/safe_path.h"
#include "importers/import_util.h"

namespace fs = std::filesystem;

namespace janus::importers {

namespace {

// Every number of a text file, separated by white space or commas.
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

std::string WriteSynthia(const fs::path& src, const fs::path& out, const std::string& side) {
  const std::map<std::string, std::string> cams = {{"front", "Omni_F"}, {"rear", "Omni_B"}};
  const fs::path rgb_f = src / "RGB" / side / "Omni_F";
  const auto frames = ListImages(rgb_f);
  const fs::path intrinsics = src / "CameraParams" / "intrinsics.txt";
  const auto intr = ReadNumbers(intrinsics);
  if (intr.size() < 3) JANUS_INPUT_ERROR(intrinsics.string() << ": expected focal, cx, cy");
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
          JANUS_INPUT_ERROR(dpath.string() << ": depth map is " << d.cols << "x" << d.rows << ", RGB is " << W
                                           << "x" << H);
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
        if (m.size() != 16)
          JANUS_INPUT_ERROR(ppath.string() << ": expected 16 numbers (4x4 column-major world_from_camera)");
        // SYNTHIA: column-major 4x4, y up. janus: z up: (x, y, z) = (x_s, z_s, y_s).
        const Eigen::Vector3d p_s(m[12], m[13], m[14]);
        const Eigen::Vector3d fwd_s(m[8], m[9], m[10]);  // camera z axis in world
        FramePose fp;
        fp.frame = static_cast<int>(f);
        fp.t = static_cast<double>(f);
        const Eigen::Vector3d p(p_s.x(), p_s.z(), 0);
        fp.world_from_vehicle = VehiclePose(p, std::atan2(fwd_s.z(), fwd_s.x()));
        fp.gps = p.head<2>();
        fp.distance_m = poses.empty() ? 0
                                      : poses.back().distance_m +
                                            (p - poses.back().world_from_vehicle.translation).norm();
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
  return "imported SYNTHIA " + std::to_string(frames.size()) + " frames (" + std::to_string(t.cameras.size()) +
         " cameras)";
}

}  // namespace

std::string ImportSynthia(const fs::path& src, const fs::path& out, const std::string& side) {
  std::string summary;
  BuildAtomically(out, [&](const fs::path& tmp) { summary = WriteSynthia(src, tmp, side); });
  return summary + " -> " + out.string();
}

}  // namespace janus::importers
