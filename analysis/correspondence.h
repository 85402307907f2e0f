// Dense ground-truth correspondences between two frames with depth, pose and calibration:
// the supervision janus learns from in simulation (docs/learning.md).
//
// A point of frame A (pixel + its planar depth) is back-projected, moved into frame B's
// camera and projected; it corresponds to B's pixel there only when B sees the same surface:
// in front of B, inside B's image, and B's own depth at that pixel agrees with the point's
// depth in B (|z_in_B - depth_B| <= tol * depth_B). Anything else is outside or occluded and
// dropped. Works on any dataset with depth and poses (rendered or imported).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "analysis/covisibility.h"

namespace janus {

struct CorrespondenceOptions {
  int stride = 16;                    // Sample A at the centres of stride x stride cells.
  double depth_rel_tolerance = 0.05;  // Relative depth agreement required in B.
  double max_depth_m = 0;             // Ignore A points farther than this; 0 = no limit.
  void Check() const;
};

// One correspondence: a point of A and where B sees it.
struct Correspondence {
  Eigen::Vector2d pixel_a;  // Continuous pixel position in A (u right, v down).
  Eigen::Vector2d pixel_b;  // Its projection in B.
  double depth_a = 0;       // Planar depth in A, metres.
  double depth_b = 0;       // Planar depth of the point in B, metres.
  int cell_a = -1;          // Index r * cols + c of A's stride grid cell holding pixel_a.
  int cell_b = -1;          // Index of B's stride grid cell holding pixel_b.
};

struct CorrespondenceResult {
  std::vector<Correspondence> matches;  // In A's row-major cell order.
  int cols_a = 0, rows_a = 0;           // A's grid (width / stride, height / stride).
  int cols_b = 0, rows_b = 0;           // B's grid.
  long sampled = 0;                     // Points of A with a depth return.
  long outside = 0;                     // Behind B or outside its image.
  long occluded = 0;                    // Inside B's image but B sees another surface.
};

// Correspondences of A's cell centres in B. InputError when a depth map does not match its
// camera or holds a negative or non-finite value.
CorrespondenceResult CellCorrespondences(const CovisibilityView& a, const CovisibilityView& b,
                                         const CorrespondenceOptions& options = {});

}  // namespace janus
