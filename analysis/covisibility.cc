#include "analysis/covisibility.h"

#include <cmath>

#include "core/error.h"

namespace janus {
void CheckCovisibilityView(const CovisibilityView& v, const char* what, const char* which) {
  if (v.depth.type() != CV_32FC1)
    JANUS_INPUT_ERROR(what << ": depth of frame " << which << " is not single-channel float32");
  if (v.depth.cols != v.camera.width || v.depth.rows != v.camera.height)
    JANUS_INPUT_ERROR(what << ": depth of frame " << which << " is " << v.depth.cols << "x"
                           << v.depth.rows << " but its camera is " << v.camera.width << "x"
                           << v.camera.height);
}

ViewPairMotion CheckedViewPairMotion(const CovisibilityView& a, const CovisibilityView& b, const char* what) {
  CheckCovisibilityView(a, what, "A");
  CheckCovisibilityView(b, what, "B");
  const Pose b_from_a = b.world_from_camera.Inverse() * a.world_from_camera;
  return {b_from_a.rotation.toRotationMatrix(), b_from_a.translation};
}

std::optional<PixelInB> ProjectIntoB(const ViewPairMotion& b_from_a, const Camera& camera_a,
                                     const Camera& camera_b, int u, int v, float z) {
  const Eigen::Vector3d p_b = b_from_a.R * camera_a.Backproject(Eigen::Vector2d(u + 0.5, v + 0.5), z) + b_from_a.t;
  if (p_b.z() <= 1e-6) return std::nullopt;
  PixelInB in_b;
  in_b.pixel = camera_b.Project(p_b);
  in_b.u = static_cast<int>(std::floor(in_b.pixel.x()));
  in_b.v = static_cast<int>(std::floor(in_b.pixel.y()));
  in_b.depth = p_b.z();
  if (in_b.u < 0 || in_b.v < 0 || in_b.u >= camera_b.width || in_b.v >= camera_b.height) return std::nullopt;
  return in_b;
}

void CovisibilityOptions::Check() const {
  JANUS_CHECK_OPTION(CovisibilityOptions, depth_rel_tolerance, depth_rel_tolerance > 0);
  JANUS_CHECK_OPTION(CovisibilityOptions, stride, stride >= 1);
}

CovisibilityResult Covisibility(const CovisibilityView& a, const CovisibilityView& b,
                                const CovisibilityOptions& options) {
  options.Check();
  const ViewPairMotion b_from_a = CheckedViewPairMotion(a, b, "covisibility");
  CovisibilityResult r;
  for (int v = 0; v < a.depth.rows; v += options.stride) {
    const float* row = a.depth.ptr<float>(v);
    for (int u = 0; u < a.depth.cols; u += options.stride) {
      const float z = row[u];
      if (!std::isfinite(z) || z < 0)
        JANUS_INPUT_ERROR("covisibility: depth of frame A at (" << u << ", " << v << ") is " << z);
      if (z == 0) continue;
      ++r.valid;
      const std::optional<PixelInB> in_b = ProjectIntoB(b_from_a, a.camera, b.camera, u, v, z);
      if (!in_b) {
        ++r.outside;
        continue;
      }
      if (SameSurface(in_b->depth, b.depth.at<float>(in_b->v, in_b->u), options.depth_rel_tolerance)) {
        ++r.visible;
      } else {
        ++r.occluded;
      }
    }
  }
  r.fraction = r.valid > 0 ? static_cast<double>(r.visible) / r.valid : 0.0;
  return r;
}

CovisibilityView DatasetView(const Dataset& dataset, const std::string& traverse,
                             const std::string& camera, int frame) {
  const std::vector<FramePose> poses = dataset.ReadPoses(traverse);
  if (frame < 0 || frame >= static_cast<int>(poses.size()))
    JANUS_INPUT_ERROR(dataset.root().string() << "/" << traverse << ": no frame " << frame
                                              << " (has " << poses.size() << ")");
  const MountedCamera cam = dataset.ReadCalib(traverse, camera);
  CovisibilityView view;
  view.depth = dataset.ReadDepth(traverse, camera, frame);
  view.camera = cam.camera;
  view.world_from_camera = WorldFromCamera(poses[frame].world_from_vehicle, cam.camera_from_vehicle);
  return view;
}

void CovisibilityProfileOptions::Check() const {
  JANUS_CHECK_OPTION(CovisibilityProfileOptions, step_m, step_m > 0);
  JANUS_CHECK_OPTION(CovisibilityProfileOptions, max_offset_m, max_offset_m >= min_offset_m);
  JANUS_CHECK_OPTION(CovisibilityProfileOptions, query_stride, query_stride >= 1);
  covisibility.Check();
}

CovisibilityProfile ComputeCovisibilityProfile(const Dataset& dataset, const std::string& query_traverse,
                                               const std::string& query_camera,
                                               const std::string& reference_traverse,
                                               const std::string& reference_camera,
                                               const CovisibilityProfileOptions& options) {
  options.Check();
  const std::vector<FramePose> query = dataset.ReadPoses(query_traverse);
  const std::vector<FramePose> ref = dataset.ReadPoses(reference_traverse);
  const MountedCamera ref_cam = dataset.ReadCalib(reference_traverse, reference_camera);
  double spacing = dataset.ReadTraverse(reference_traverse).frame_spacing_m;
  if (spacing <= 0 && ref.size() > 1) spacing = std::abs(ref[1].distance_m - ref[0].distance_m);
  std::vector<CovisibilityView> ref_views(ref.size());
  std::vector<bool> loaded(ref.size(), false);
  auto ref_view = [&](int f) -> const CovisibilityView& {
    if (!loaded[f]) {
      ref_views[f].depth = dataset.ReadDepth(reference_traverse, reference_camera, f);
      ref_views[f].camera = ref_cam.camera;
      ref_views[f].world_from_camera = WorldFromCamera(ref[f].world_from_vehicle, ref_cam.camera_from_vehicle);
      loaded[f] = true;
    }
    return ref_views[f];
  };
  CovisibilityProfile p;
  for (double o = options.min_offset_m; o <= options.max_offset_m + 1e-9; o += options.step_m)
    p.offsets_m.push_back(o);
  std::vector<double> sum(p.offsets_m.size(), 0.0);
  p.pairs.assign(p.offsets_m.size(), 0);
  for (size_t q = 0; q < query.size(); q += options.query_stride) {
    const CovisibilityView qv = DatasetView(dataset, query_traverse, query_camera, static_cast<int>(q));
    for (size_t k = 0; k < p.offsets_m.size(); ++k) {
      const double target = query[q].distance_m + p.offsets_m[k];
      int best = -1;
      double best_d = 0.5 * spacing + 1e-6;
      for (size_t f = 0; f < ref.size(); ++f) {
        const double d = std::abs(ref[f].distance_m - target);
        if (d <= best_d) {
          best_d = d;
          best = static_cast<int>(f);
        }
      }
      if (best < 0) continue;
      sum[k] += Covisibility(qv, ref_view(best), options.covisibility).fraction;
      ++p.pairs[k];
    }
  }
  p.mean.resize(sum.size());
  for (size_t k = 0; k < sum.size(); ++k) {
    p.mean[k] = p.pairs[k] > 0 ? sum[k] / p.pairs[k] : 0.0;
    if (p.mean[k] > p.peak) {
      p.peak = p.mean[k];
      p.peak_offset_m = p.offsets_m[k];
    }
  }
  return p;
}

}  // namespace janus

// ---------------------------------------------------------------- ground truth

#include "analysis/ground_truth.h"
#include "core/progress.h"

namespace janus {

void CovisibilityGroundTruthOptions::Check() const {
  JANUS_CHECK_OPTION(CovisibilityGroundTruthOptions, search_radius_m, search_radius_m > 0);
  JANUS_CHECK_OPTION(CovisibilityGroundTruthOptions, min_fraction,
                     min_fraction >= 0 && min_fraction <= 1);
  covisibility.Check();
}

GroundTruth GroundTruthFromCovisibility(const Dataset& dataset, const std::string& ref_traverse,
                                        const std::string& ref_camera,
                                        const std::string& query_traverse,
                                        const std::string& query_camera,
                                        const CovisibilityGroundTruthOptions& options) {
  options.Check();
  if (!dataset.HasDepth(query_traverse, query_camera))
    JANUS_INPUT_ERROR((dataset.root() / query_traverse / query_camera / "depth").string()
                      << ": covisibility ground truth needs the query camera's depth");
  if (!dataset.HasDepth(ref_traverse, ref_camera))
    JANUS_INPUT_ERROR((dataset.root() / ref_traverse / ref_camera / "depth").string()
                      << ": covisibility ground truth needs the reference camera's depth");
  GroundTruth gt = GroundTruthFromDataset(dataset, ref_traverse, query_traverse);
  gt.source = "covisibility";
  const int nq = gt.num_queries();
  const int nr = static_cast<int>(gt.reference_positions.size());
  std::vector<CovisibilityView> refs(nr);
  for (int r = 0; r < nr; ++r) refs[r] = DatasetView(dataset, ref_traverse, ref_camera, r);
  Progress progress("covisibility ground truth", nq);
  for (int q = 0; q < nq; ++q) {
    const CovisibilityView view = DatasetView(dataset, query_traverse, query_camera, q);
    int best = -1;
    double best_fraction = -1;
    for (int r = 0; r < nr; ++r) {
      if ((gt.reference_positions[r] - gt.query_positions[q]).norm() > options.search_radius_m)
        continue;
      const double f = Covisibility(view, refs[r], options.covisibility).fraction;
      if (f > best_fraction) {
        best_fraction = f;
        best = r;
      }
    }
    gt.correct[q] = (best >= 0 && best_fraction >= options.min_fraction) ? std::vector<int>{best}
                                                                          : std::vector<int>{};
    progress.Tick();
  }
  return gt;
}

}  // namespace janus
