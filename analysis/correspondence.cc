#include "analysis/correspondence.h"

#include <cmath>

#include "core/error.h"

namespace janus {
namespace {

float DepthAt(const cv::Mat& depth, int u, int v, const char* which) {
  const float z = depth.at<float>(v, u);
  if (!std::isfinite(z) || z < 0)
    JANUS_INPUT_ERROR("correspondences: depth of frame " << which << " at (" << u << ", " << v
                      << ") is " << z << " (must be finite and >= 0)");
  return z;
}

}  // namespace

void CorrespondenceOptions::Check() const {
  JANUS_CHECK_OPTION(CorrespondenceOptions, stride, stride >= 1);
  JANUS_CHECK_OPTION(CorrespondenceOptions, depth_rel_tolerance, depth_rel_tolerance > 0);
  JANUS_CHECK_OPTION(CorrespondenceOptions, max_depth_m, max_depth_m >= 0);
}

CorrespondenceResult CellCorrespondences(const CovisibilityView& a, const CovisibilityView& b,
                                         const CorrespondenceOptions& options) {
  options.Check();
  const ViewPairMotion b_from_a = CheckedViewPairMotion(a, b, "correspondences");
  const int s = options.stride;
  CorrespondenceResult r;
  r.cols_a = a.camera.width / s;
  r.rows_a = a.camera.height / s;
  r.cols_b = b.camera.width / s;
  r.rows_b = b.camera.height / s;
  for (int row = 0; row < r.rows_a; ++row) {
    for (int col = 0; col < r.cols_a; ++col) {
      // The pixel at the cell centre: pixel (u, v) covers [u, u+1) x [v, v+1).
      const int u = col * s + s / 2, v = row * s + s / 2;
      const float z = DepthAt(a.depth, u, v, "A");
      if (z == 0 || (options.max_depth_m > 0 && z > options.max_depth_m)) continue;
      ++r.sampled;
      const std::optional<PixelInB> in_b = ProjectIntoB(b_from_a, a.camera, b.camera, u, v, z);
      if (!in_b || in_b->u / s >= r.cols_b || in_b->v / s >= r.rows_b) {  // Or in B's partial last cells.
        ++r.outside;
        continue;
      }
      if (!SameSurface(in_b->depth, DepthAt(b.depth, in_b->u, in_b->v, "B"), options.depth_rel_tolerance)) {
        ++r.occluded;
        continue;
      }
      Correspondence c;
      c.pixel_a = Eigen::Vector2d(u + 0.5, v + 0.5);
      c.pixel_b = in_b->pixel;
      c.depth_a = z;
      c.depth_b = in_b->depth;
      c.cell_a = row * r.cols_a + col;
      c.cell_b = (in_b->v / s) * r.cols_b + in_b->u / s;
      r.matches.push_back(c);
    }
  }
  return r;
}

}  // namespace janus
