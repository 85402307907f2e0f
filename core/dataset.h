// The dataset layout (docs/dataset_format.md is the contract):
//
//   <dataset>/dataset.yaml              generator, version, seed, units, label table, traverses
//   <dataset>/world/scene.json          (rendered datasets) every object of the world
//   <dataset>/<traverse>/traverse.yaml  condition, direction, frame spacing, cameras
//   <dataset>/<traverse>/poses.csv      frame,t,distance_m,x,y,z,qw,qx,qy,qz,gps_x,gps_y
//   <dataset>/<traverse>/<camera>/calib.yaml   K, width, height, camera_from_vehicle
//   <dataset>/<traverse>/<camera>/rgb/000000.png
//   <dataset>/<traverse>/<camera>/depth/000000.exr   float32 metres, planar z, 0 = no return
//   <dataset>/<traverse>/<camera>/labels/000000.png  uint8 SYNTHIA class ids
//
// Poses in poses.csv are world_from_vehicle; calib.yaml holds camera_from_vehicle.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.h"
#include "core/yaml_fields.h"

namespace janus {

// SYNTHIA class ids used in label maps.
enum LabelId : unsigned char {
  kVoid = 0,
  kSky = 1,
  kBuilding = 2,
  kRoad = 3,
  kSidewalk = 4,
  kFence = 5,
  kVegetation = 6,
  kPole = 7,
  kCar = 8,
  kTrafficSign = 9,
  kPedestrian = 10,
  kBicycle = 11,
  kLaneMarking = 12,
  kTrafficLight = 15,
};
// (id, name) for every class, in id order.
const std::vector<std::pair<int, std::string>>& LabelTable();

// One row of poses.csv.
struct FramePose {
  int frame = 0;                       // Frame index, 0-based, contiguous.
  double t = 0;                        // Time, seconds from the traverse start.
  double distance_m = 0;               // Distance along the route, metres.
  Pose world_from_vehicle;             // Exact vehicle pose.
  Eigen::Vector2d gps = Eigen::Vector2d::Zero();  // GPS-like noisy position (x, y), metres.
};

// traverse.yaml.
struct TraverseInfo {
  std::string name;                    // Folder name.
  std::string condition;               // Condition name (preset or interpolation).
  std::map<std::string, double> condition_params;  // All named condition parameters.
  // An interpolated condition (sim/condition.h Interpolate): the two presets and the degree
  // alpha in [0, 1] (0 = condition_from). Empty condition_from: not an interpolation.
  std::string condition_from, condition_to;
  double condition_alpha = 0;
  std::string direction = "forward";   // "forward", "backward" or "unknown" (imports).
  double frame_spacing_m = 0;          // Metres between frames; 0 when unknown.
  int num_frames = 0;                  // Number of frames.
  std::vector<std::string> cameras;    // Camera folder names.
  std::map<std::string, std::string> extra;  // Free-form metadata (source, seed, ...).
};

// dataset.yaml.
struct DatasetInfo {
  std::string name;                    // Human-readable name.
  std::string generator = "janus";     // What wrote it ("janus generate", "janus import ...").
  std::string generator_version;       // Version of the generator.
  unsigned long long seed = 0;         // World seed (0 for imports).
  std::string units = "metres";        // Always metres.
  std::vector<std::string> traverses;  // Traverse folder names.
  // dataset.yaml's optional keys, read and written in this order (then the label table and
  // the required `traverses`).
  JANUS_YAML_FIELDS(name, generator, generator_version, seed, units)
};

// A dataset on disk, read lazily. Every accessor throws InputError naming the file.
class Dataset {
 public:
  static Dataset Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const DatasetInfo& info() const { return info_; }
  bool HasTraverse(const std::string& traverse) const;

  TraverseInfo ReadTraverse(const std::string& traverse) const;
  std::vector<FramePose> ReadPoses(const std::string& traverse) const;
  MountedCamera ReadCalib(const std::string& traverse, const std::string& camera) const;

  std::filesystem::path RgbPath(const std::string& traverse, const std::string& camera, int frame) const;
  std::filesystem::path DepthPath(const std::string& traverse, const std::string& camera, int frame) const;
  std::filesystem::path LabelsPath(const std::string& traverse, const std::string& camera, int frame) const;
  bool HasDepth(const std::string& traverse, const std::string& camera) const;
  bool HasLabels(const std::string& traverse, const std::string& camera) const;

  cv::Mat ReadRgb(const std::string& traverse, const std::string& camera, int frame) const;     // CV_8UC3 BGR
  cv::Mat ReadDepth(const std::string& traverse, const std::string& camera, int frame) const;   // CV_32FC1 m
  cv::Mat ReadLabels(const std::string& traverse, const std::string& camera, int frame) const;  // CV_8UC1

 private:
  void CheckFrameFile(const std::string& traverse, const std::string& camera, int frame,
                      const std::filesystem::path& path) const;
  void CheckFrameSize(const std::string& traverse, const std::string& camera,
                      const cv::Mat& image, const std::filesystem::path& path) const;

  std::filesystem::path root_;
  DatasetInfo info_;
};

// Writes the layout. Every file is written atomically.
class DatasetWriter {
 public:
  explicit DatasetWriter(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }

  void WriteInfo(const DatasetInfo& info) const;
  void WriteTraverse(const TraverseInfo& traverse) const;
  void WritePoses(const std::string& traverse, const std::vector<FramePose>& poses) const;
  void WriteCalib(const std::string& traverse, const MountedCamera& camera) const;
  void WriteRgb(const std::string& traverse, const std::string& camera, int frame, const cv::Mat& bgr) const;
  void WriteDepth(const std::string& traverse, const std::string& camera, int frame, const cv::Mat& depth_m) const;
  void WriteLabels(const std::string& traverse, const std::string& camera, int frame, const cv::Mat& labels) const;

 private:
  std::filesystem::path root_;
};

// "000042"
std::string FrameName(int frame);

}  // namespace janus
