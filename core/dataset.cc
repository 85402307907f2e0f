#include "core/dataset.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "core/csv.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/options.h"
#include "core/safe_path.h"

namespace fs = std::filesystem;

namespace janus {

const std::vector<std::pair<int, std::string>>& LabelTable() {
  static const std::vector<std::pair<int, std::string>> table = {
      {0, "void"},      {1, "sky"},          {2, "building"},      {3, "road"},
      {4, "sidewalk"},  {5, "fence"},        {6, "vegetation"},    {7, "pole"},
      {8, "car"},       {9, "traffic_sign"}, {10, "pedestrian"},   {11, "bicycle"},
      {12, "lane_marking"}, {15, "traffic_light"}};
  return table;
}

std::string FrameName(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", frame);
  return buf;
}

namespace {

// Shortest round-trip representation of a double (exact on read-back).
std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  // Prefer a shorter representation when it round-trips.
  for (int prec = 6; prec < 17; ++prec) {
    char s[40];
    std::snprintf(s, sizeof(s), "%.*g", prec, v);
    if (std::strtod(s, nullptr) == v) return s;
  }
  return buf;
}

std::string Emit(const YAML::Emitter& e) { return std::string(e.c_str()) + "\n"; }

void EmitPose(YAML::Emitter& e, const Pose& p) {
  const Eigen::Matrix4d m = p.Matrix();
  e << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e << YAML::Value << Num(m(r, c));
  e << YAML::EndSeq;
}

Eigen::Matrix4d ReadMatrix(YamlMap& map, const std::string& key, int rows, int cols) {
  std::vector<double> v;
  map.Require(key, &v);
  if (static_cast<int>(v.size()) != rows * cols)
    map.Fail(key, "expected " + std::to_string(rows * cols) + " numbers (row-major " +
                      std::to_string(rows) + "x" + std::to_string(cols) + "), got " +
                      std::to_string(v.size()));
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double x = v[r * cols + c];
      if (!std::isfinite(x)) map.Fail(key, "values must be finite");
      m(r, c) = x;
    }
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------- reader

Dataset Dataset::Open(const fs::path& root) {
  Dataset d;
  d.root_ = root;
  const fs::path file = root / "dataset.yaml";
  if (!fs::exists(file))
    JANUS_INPUT_ERROR(file.string() << ": not a janus dataset (dataset.yaml is missing)");
  YamlMap map(LoadYamlFile(file), file.string());
  GetYamlFields(&map, &d.info_);
  map.Require("traverses", &d.info_.traverses);
  map.Raw("labels");
  map.Finish();
  if (d.info_.units != "metres") map.Fail("units", "must be 'metres', got '" + d.info_.units + "'");
  // Traverse names become folders under the root: plain names only, each once.
  std::set<std::string> seen;
  for (const auto& t : d.info_.traverses) {
    CheckSafeName(t, map.Where("traverses") + ": key 'traverses'", "traverse name");
    if (!seen.insert(t).second)
      map.Fail("traverses", "traverse '" + t + "' is listed twice");
  }
  return d;
}

bool Dataset::HasTraverse(const std::string& t) const {
  for (const auto& n : info_.traverses)
    if (n == t) return true;
  return false;
}

TraverseInfo Dataset::ReadTraverse(const std::string& traverse) const {
  if (!HasTraverse(traverse))
    JANUS_INPUT_ERROR((root_ / "dataset.yaml").string()
                      << ": no traverse named '" << traverse << "'");
  const fs::path file = root_ / traverse / "traverse.yaml";
  YamlMap map(LoadYamlFile(file), file.string());
  TraverseInfo t;
  t.name = traverse;
  map.Get("condition", &t.condition);
  YamlMap params = map.Child("condition_params");
  for (const auto& k : params.Keys()) {
    double v = 0;
    params.Get(k, &v);
    t.condition_params[k] = v;
  }
  map.Get("condition_from", &t.condition_from);
  map.Get("condition_to", &t.condition_to);
  const bool has_alpha = map.Has("condition_alpha");
  map.Get("condition_alpha", &t.condition_alpha);
  map.Get("direction", &t.direction);
  map.Get("frame_spacing_m", &t.frame_spacing_m);
  map.Require("num_frames", &t.num_frames);
  map.Require("cameras", &t.cameras);
  YamlMap extra = map.Child("extra");
  for (const auto& k : extra.Keys()) {
    std::string v;
    extra.Get(k, &v);
    t.extra[k] = v;
  }
  map.Finish();
  if (t.num_frames < 0) map.Fail("num_frames", "must be >= 0");
  // Camera names become folders, the condition a figure title: plain names only.
  std::set<std::string> seen;
  for (const auto& c : t.cameras) {
    CheckSafeName(c, map.Where("cameras") + ": key 'cameras'", "camera name");
    if (!seen.insert(c).second) map.Fail("cameras", "camera '" + c + "' is listed twice");
  }
  if (!t.condition.empty())
    CheckSafeName(t.condition, map.Where("condition") + ": key 'condition'", "condition name");
  if (t.condition_from.empty() != t.condition_to.empty() ||
      t.condition_from.empty() == has_alpha)
    map.Fail(t.condition_from.empty() && t.condition_to.empty() ? "condition_alpha" : "condition_from",
             "condition_from, condition_to and condition_alpha come together (an interpolated "
             "condition) or not at all");
  if (!t.condition_from.empty()) {
    CheckSafeName(t.condition_from, map.Where("condition_from") + ": key 'condition_from'",
                  "condition name");
    CheckSafeName(t.condition_to, map.Where("condition_to") + ": key 'condition_to'",
                  "condition name");
    if (!(t.condition_alpha >= 0 && t.condition_alpha <= 1))
      map.Fail("condition_alpha", "must be in [0, 1]");
  }
  if (t.direction != "forward" && t.direction != "backward" && t.direction != "unknown")
    map.Fail("direction", "must be forward, backward or unknown, got '" + t.direction + "'");
  return t;
}

std::vector<FramePose> Dataset::ReadPoses(const std::string& traverse) const {
  const fs::path file = root_ / traverse / "poses.csv";
  CsvReader csv(ReadFile(file));
  std::vector<FramePose> poses;
  const std::string header = "frame,t,distance_m,x,y,z,qw,qx,qy,qz,gps_x,gps_y";
  bool header_read = false;
  while (csv.Next()) {
    const int lineno = csv.line_number();
    if (!header_read) {
      if (lineno != 1 || csv.line() != header)
        JANUS_INPUT_ERROR(file.string() << ":1: header must be '" << header << "'");
      header_read = true;
      continue;
    }
    const std::vector<std::string>& f = csv.fields();
    if (f.size() != 12)
      JANUS_INPUT_ERROR(file.string() << ":" << lineno << ": expected 12 fields, got "
                                      << f.size());
    double v[12];
    for (int i = 0; i < 12; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(f[i].c_str(), &end);
      if (f[i].empty() || *end != '\0' || !std::isfinite(v[i]))
        JANUS_INPUT_ERROR(file.string() << ":" << lineno << ": field '"
                                        << SplitFields(header)[i] << "' = '" << f[i]
                                        << "' is not a finite number");
    }
    // Compared as a double before any conversion: a frame beyond int's range (found by
    // fuzz/dataset under UBSan) or a fraction such as 1.5 is out of order, not a wrapped int.
    if (v[0] != static_cast<double>(poses.size()))
      JANUS_INPUT_ERROR(file.string() << ":" << lineno << ": frame " << f[0]
                                      << " out of order (expected " << poses.size() << ")");
    FramePose p;
    p.frame = static_cast<int>(poses.size());
    p.t = v[1];
    p.distance_m = v[2];
    p.world_from_vehicle.translation = {v[3], v[4], v[5]};
    p.world_from_vehicle.rotation = Eigen::Quaterniond(v[6], v[7], v[8], v[9]);
    const double n = p.world_from_vehicle.rotation.norm();
    if (std::abs(n - 1.0) > 1e-6)
      JANUS_INPUT_ERROR(file.string() << ":" << lineno << ": quaternion norm " << n
                                      << ". Violated constraint: |q| = 1");
    p.gps = {v[10], v[11]};
    poses.push_back(p);
  }
  if (csv.line_number() == 0) JANUS_INPUT_ERROR(file.string() << ": empty file (truncated?)");
  if (!header_read) JANUS_INPUT_ERROR(file.string() << ":1: header must be '" << header << "'");
  // One row per frame: a reader indexing poses by frame never runs past the end.
  if (HasTraverse(traverse) && fs::exists(root_ / traverse / "traverse.yaml")) {
    const int n = ReadTraverse(traverse).num_frames;
    if (static_cast<int>(poses.size()) != n)
      JANUS_INPUT_ERROR(file.string() << ": " << poses.size() << " rows, but "
                                      << (root_ / traverse / "traverse.yaml").string()
                                      << " has num_frames: " << n
                                      << ". Violated constraint: one row per frame");
  }
  return poses;
}

MountedCamera Dataset::ReadCalib(const std::string& traverse, const std::string& camera) const {
  const fs::path file = root_ / traverse / camera / "calib.yaml";
  YamlMap map(LoadYamlFile(file), file.string());
  MountedCamera mc;
  mc.name = camera;
  map.Get("camera", &mc.name);
  map.Require("width", &mc.camera.width);
  map.Require("height", &mc.camera.height);
  const Eigen::Matrix4d K = ReadMatrix(map, "K", 3, 3);
  mc.camera.K = K.block<3, 3>(0, 0);
  mc.camera_from_vehicle = Pose::FromMatrix(ReadMatrix(map, "camera_from_vehicle", 4, 4));
  map.Finish();
  if (mc.camera.width <= 0) map.Fail("width", "must be > 0");
  if (mc.camera.height <= 0) map.Fail("height", "must be > 0");
  if (!(mc.camera.fx() > 0 && mc.camera.fy() > 0)) map.Fail("K", "focal lengths must be > 0");
  return mc;
}

fs::path Dataset::RgbPath(const std::string& t, const std::string& c, int f) const {
  return root_ / t / c / "rgb" / (FrameName(f) + ".png");
}
fs::path Dataset::DepthPath(const std::string& t, const std::string& c, int f) const {
  return root_ / t / c / "depth" / (FrameName(f) + ".exr");
}
fs::path Dataset::LabelsPath(const std::string& t, const std::string& c, int f) const {
  return root_ / t / c / "labels" / (FrameName(f) + ".png");
}
bool Dataset::HasDepth(const std::string& t, const std::string& c) const {
  return fs::is_directory(root_ / t / c / "depth");
}
bool Dataset::HasLabels(const std::string& t, const std::string& c) const {
  return fs::is_directory(root_ / t / c / "labels");
}

void Dataset::CheckFrameFile(const std::string& t, const std::string& c, int f,
                             const fs::path& path) const {
  if (f < 0) JANUS_INPUT_ERROR(path.string() << ": frame " << f << " < 0");
  // The file must stay under the dataset (a symlinked frame or folder pointing outside
  // is refused) and be a regular file (a FIFO or device would block or never end).
  CheckInside(root_, path, "frame file");
  CheckRegularFileIfExists(path);
}

void Dataset::CheckFrameSize(const std::string& t, const std::string& c, const cv::Mat& m,
                             const fs::path& path) const {
  if (!fs::exists(root_ / t / c / "calib.yaml")) return;  // nothing to compare against
  const MountedCamera cam = ReadCalib(t, c);
  if (m.cols != cam.camera.width || m.rows != cam.camera.height)
    JANUS_INPUT_ERROR(path.string() << ": frame is " << m.cols << "x" << m.rows
                                    << " (W x H), expected " << cam.camera.width << "x"
                                    << cam.camera.height
                                    << " (calib.yaml). Violated constraint: every frame has "
                                       "the camera's size");
}

cv::Mat Dataset::ReadRgb(const std::string& t, const std::string& c, int f) const {
  const fs::path path = RgbPath(t, c, f);
  CheckFrameFile(t, c, f, path);
  cv::Mat m = ReadImage(path, cv::IMREAD_COLOR);
  CheckFrameSize(t, c, m, path);
  return m;
}
cv::Mat Dataset::ReadDepth(const std::string& t, const std::string& c, int f) const {
  const fs::path path = DepthPath(t, c, f);
  CheckFrameFile(t, c, f, path);
  cv::Mat m = ReadDepthExr(path);
  CheckFrameSize(t, c, m, path);
  return m;
}
cv::Mat Dataset::ReadLabels(const std::string& t, const std::string& c, int f) const {
  const fs::path path = LabelsPath(t, c, f);
  CheckFrameFile(t, c, f, path);
  cv::Mat m = ReadImage(path, cv::IMREAD_UNCHANGED);
  if (m.type() != CV_8UC1)
    JANUS_INPUT_ERROR(path.string() << ": labels must be a single-channel 8-bit PNG");
  CheckFrameSize(t, c, m, path);
  // Class ids are 0..254 (255 cannot be rendered: ids are stored as id + 1 in alpha).
  for (int r = 0; r < m.rows; ++r) {
    const uint8_t* row = m.ptr<uint8_t>(r);
    for (int x = 0; x < m.cols; ++x)
      if (row[x] == 255)
        JANUS_INPUT_ERROR(path.string() << ": class id 255 at pixel (" << x << ", " << r
                                        << "). Violated constraint: class ids 0..254");
  }
  return m;
}

// ---------------------------------------------------------------------------- writer

void DatasetWriter::WriteInfo(const DatasetInfo& info) const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitYamlFields(e, info);
  e << YAML::Key << "labels" << YAML::Value << YAML::BeginMap;
  for (const auto& [id, name] : LabelTable()) e << YAML::Key << id << YAML::Value << name;
  e << YAML::EndMap;
  e << YAML::Key << "traverses" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : info.traverses) e << t;
  e << YAML::EndSeq << YAML::EndMap;
  WriteFileAtomic(root_ / "dataset.yaml", Emit(e));
}

void DatasetWriter::WriteTraverse(const TraverseInfo& t) const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "condition" << YAML::Value << t.condition;
  e << YAML::Key << "condition_params" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : t.condition_params) e << YAML::Key << k << YAML::Value << Num(v);
  e << YAML::EndMap;
  if (!t.condition_from.empty()) {
    e << YAML::Key << "condition_from" << YAML::Value << t.condition_from;
    e << YAML::Key << "condition_to" << YAML::Value << t.condition_to;
    e << YAML::Key << "condition_alpha" << YAML::Value << ShortestDouble(t.condition_alpha);
  }
  e << YAML::Key << "direction" << YAML::Value << t.direction;
  e << YAML::Key << "frame_spacing_m" << YAML::Value << Num(t.frame_spacing_m);
  e << YAML::Key << "num_frames" << YAML::Value << t.num_frames;
  e << YAML::Key << "cameras" << YAML::Value << YAML::Flow << t.cameras;
  e << YAML::Key << "extra" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : t.extra) e << YAML::Key << k << YAML::Value << YAML::DoubleQuoted << v;
  e << YAML::EndMap << YAML::EndMap;
  WriteFileAtomic(root_ / t.name / "traverse.yaml", Emit(e));
}

void DatasetWriter::WritePoses(const std::string& traverse,
                               const std::vector<FramePose>& poses) const {
  std::ostringstream s;
  s << "frame,t,distance_m,x,y,z,qw,qx,qy,qz,gps_x,gps_y\n";
  for (const auto& p : poses) {
    const auto& q = p.world_from_vehicle.rotation;
    const auto& x = p.world_from_vehicle.translation;
    s << p.frame << ',' << Num(p.t) << ',' << Num(p.distance_m) << ',' << Num(x.x()) << ','
      << Num(x.y()) << ',' << Num(x.z()) << ',' << Num(q.w()) << ',' << Num(q.x()) << ','
      << Num(q.y()) << ',' << Num(q.z()) << ',' << Num(p.gps.x()) << ',' << Num(p.gps.y())
      << '\n';
  }
  WriteFileAtomic(root_ / traverse / "poses.csv", s.str());
}

void DatasetWriter::WriteCalib(const std::string& traverse, const MountedCamera& mc) const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "camera" << YAML::Value << mc.name;
  e << YAML::Key << "width" << YAML::Value << mc.camera.width;
  e << YAML::Key << "height" << YAML::Value << mc.camera.height;
  e << YAML::Key << "K" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e << Num(mc.camera.K(r, c));
  e << YAML::EndSeq;
  e << YAML::Key << "camera_from_vehicle" << YAML::Value;
  EmitPose(e, mc.camera_from_vehicle);
  e << YAML::EndMap;
  WriteFileAtomic(root_ / traverse / mc.name / "calib.yaml", Emit(e));
}

void DatasetWriter::WriteRgb(const std::string& t, const std::string& c, int f,
                             const cv::Mat& bgr) const {
  WriteImage(root_ / t / c / "rgb" / (FrameName(f) + ".png"), bgr);
}
void DatasetWriter::WriteDepth(const std::string& t, const std::string& c, int f,
                               const cv::Mat& depth) const {
  WriteDepthExr(root_ / t / c / "depth" / (FrameName(f) + ".exr"), depth);
}
void DatasetWriter::WriteLabels(const std::string& t, const std::string& c, int f,
                                const cv::Mat& labels) const {
  if (labels.type() != CV_8UC1) JANUS_FAILURE("labels must be CV_8UC1");
  WriteImage(root_ / t / c / "labels" / (FrameName(f) + ".png"), labels);
}

}  // namespace janus
