// Ground-truth covisibility of two frames with depth, pose and calibration.
//
// covisibility(A -> B) = the fraction of frame A's pixels with a depth return (depth > 0)
// whose 3D point projects into frame B in front of the camera, inside the image, and
// passes the depth test against B's depth map (|z_in_B - depth_B| <= tol * depth_B): the
// share of what A sees that B sees too. Used as visual ground truth (`janus evaluate --gt
// covisibility`) and to find where opposing views overlap (docs/sim.md).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/dataset.h"
#include "core/geometry.h"

namespace janus {

struct CovisibilityOptions {
  // Relative depth tolerance of the visibility test (depth maps are exact; the
  // tolerance absorbs pixel quantisation at grazing angles).
  double depth_rel_tolerance = 0.05;
  // Sample every stride-th pixel of A in both directions (1 = every pixel).
  int stride = 1;

  void Check() const;
};

// One frame: planar depth (CV_32FC1, metres, 0 = no return), intrinsics and pose.
struct CovisibilityView {
  cv::Mat depth;
  Camera camera;
  Pose world_from_camera;
};

// InputError "<what>: depth of frame <which> ..." unless the depth is CV_32FC1 of the
// camera's size.
void CheckCovisibilityView(const CovisibilityView& view, const char* what, const char* which);

// The motion that maps points of A's camera frame into B's (b_from_a = B^-1 A) as a rotation
// matrix and a translation, after checking both views (CheckCovisibilityView, "A" and "B").
struct ViewPairMotion {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};
ViewPairMotion CheckedViewPairMotion(const CovisibilityView& a, const CovisibilityView& b, const char* what);

// Where pixel (u, v) of A (its centre, u + 0.5, v + 0.5), at planar depth z > 0, lands in B.
struct PixelInB {
  Eigen::Vector2d pixel;  // Sub-pixel position in B's image.
  int u = 0, v = 0;       // The pixel of B it falls in.
  double depth = 0;       // The point's planar depth in B.
};
// The landing in B, or nothing when the point lies behind B's camera or outside its image
// (the "outside" of Covisibility and CellCorrespondences).
std::optional<PixelInB> ProjectIntoB(const ViewPairMotion& b_from_a, const Camera& camera_a,
                                     const Camera& camera_b, int u, int v, float z);
// True when B's depth `depth_at_b` at the landing pixel shows the same surface as the point at
// `depth_in_b`: depth_at_b > 0 and within depth_rel_tolerance of it (else the point is occluded).
inline bool SameSurface(double depth_in_b, float depth_at_b, double depth_rel_tolerance) {
  return depth_at_b > 0 && std::abs(depth_in_b - depth_at_b) <= depth_rel_tolerance * depth_at_b;
}

struct CovisibilityResult {
  double fraction = 0;    // visible / valid (0 when A has no valid pixel).
  long valid = 0;         // Sampled pixels of A with depth > 0.
  long visible = 0;       // Of those, visible in B.
  long outside = 0;       // Behind B or outside B's image.
  long occluded = 0;      // Inside B's image but failing the depth test.
};

// Covisibility of A in B. InputError when a depth map does not match its camera's size
// or holds a non-finite/negative value.
CovisibilityResult Covisibility(const CovisibilityView& a, const CovisibilityView& b,
                                const CovisibilityOptions& options = {});

// The view of (traverse, camera, frame) of a dataset (depth, calib, pose).
CovisibilityView DatasetView(const Dataset& dataset, const std::string& traverse,
                             const std::string& camera, int frame);

// Mean covisibility of a query camera in a reference camera as a function of where the
// reference frame is along the route: offset = reference distance_m - query distance_m
// (positive: the reference frame is farther along the route than the query). For every
// sampled query frame and offset, the reference frame nearest to distance_m + offset is
// used if it lies within half a frame spacing of it.
struct CovisibilityProfileOptions {
  double min_offset_m = -40;    // Offsets scanned, metres.
  double max_offset_m = 100;
  double step_m = 4;            // Offset step, metres (> 0).
  int query_stride = 1;         // Use every query_stride-th query frame.
  CovisibilityOptions covisibility;  // Pixel stride and depth tolerance.

  void Check() const;
};

struct CovisibilityProfile {
  std::vector<double> offsets_m;  // Scanned offsets.
  std::vector<double> mean;       // Mean covisibility at each offset (0 if no pair).
  std::vector<int> pairs;         // Number of (query, reference) pairs averaged.
  double peak_offset_m = 0;       // Offset of the highest mean.
  double peak = 0;                // The highest mean.
};

CovisibilityProfile ComputeCovisibilityProfile(const Dataset& dataset, const std::string& query_traverse,
                                               const std::string& query_camera,
                                               const std::string& reference_traverse,
                                               const std::string& reference_camera,
                                               const CovisibilityProfileOptions& options = {});

}  // namespace janus

namespace janus {

struct GroundTruth;

struct CovisibilityGroundTruthOptions {
  double search_radius_m = 80;   // Reference frames considered: within this of the query.
  double min_fraction = 0.05;    // Below this best overlap, a query has no correct frame.
  CovisibilityOptions covisibility{0.05, 4};  // Pixel stride 4 keeps it cheap.
  void Check() const;
};

// Ground truth from rendered geometry: the correct reference frame of query frame q is the
// reference frame (within search_radius_m of q's position) in which the largest fraction
// of q's pixels is visible (Covisibility(query view, reference view)); none when that
// fraction is below min_fraction. Positions are kept, so recall at radius r counts
// matches within r metres of that frame. Needs depth for the query camera.
GroundTruth GroundTruthFromCovisibility(const Dataset& dataset, const std::string& ref_traverse,
                                        const std::string& ref_camera,
                                        const std::string& query_traverse,
                                        const std::string& query_camera,
                                        const CovisibilityGroundTruthOptions& options = {});

}  // namespace janus
