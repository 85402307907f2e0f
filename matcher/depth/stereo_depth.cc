#include "matcher/depth/stereo_depth.h"

#include <cmath>
#include <filesystem>

#include <opencv2/calib3d.hpp>

#include "core/dataset.h"
#include "core/error.h"

namespace janus {

void StereoDepthOptions::Check() const {
  JANUS_CHECK_OPTION(StereoDepthOptions, right_suffix, !right_suffix.empty());
  JANUS_CHECK_OPTION(StereoDepthOptions, min_depth_m, min_depth_m > 0);
  JANUS_CHECK_OPTION(StereoDepthOptions, num_disparities,
                     num_disparities >= 0 && num_disparities % 16 == 0);
  JANUS_CHECK_OPTION(StereoDepthOptions, block_size, block_size >= 1 && block_size % 2 == 1);
  JANUS_CHECK_OPTION(StereoDepthOptions, uniqueness_ratio,
                     uniqueness_ratio >= 0 && uniqueness_ratio <= 100);
  JANUS_CHECK_OPTION(StereoDepthOptions, speckle_window_size, speckle_window_size >= 0);
  JANUS_CHECK_OPTION(StereoDepthOptions, speckle_range, speckle_range >= 0);
  JANUS_CHECK_OPTION(StereoDepthOptions, pre_filter_cap, pre_filter_cap >= 1);
}

StereoRig ResolveStereoRig(const Dataset& dataset, const std::string& traverse,
                           const std::string& camera, const StereoDepthOptions& options) {
  namespace fs = std::filesystem;
  StereoRig rig;
  rig.left_camera = camera;
  rig.right_camera = camera + options.right_suffix;
  const fs::path right_dir = dataset.root() / traverse / rig.right_camera;
  if (!fs::is_directory(right_dir / "rgb"))
    JANUS_INPUT_ERROR("stereo depth of camera '"
                      << camera << "' needs its right camera, but " << right_dir.string()
                      << "/rgb is missing (dataset without a '" << rig.right_camera
                      << "' camera; render it or choose another depth source)");
  const MountedCamera left = dataset.ReadCalib(traverse, camera);
  const MountedCamera right = dataset.ReadCalib(traverse, rig.right_camera);
  const std::string files = (dataset.root() / traverse / camera / "calib.yaml").string() +
                            " and " + (right_dir / "calib.yaml").string();
  if (left.camera.width != right.camera.width || left.camera.height != right.camera.height ||
      !left.camera.K.isApprox(right.camera.K, 1e-9))
    JANUS_INPUT_ERROR(files << ": not a rectified pair (size or K differ)");
  const Eigen::Quaterniond dq =
      left.camera_from_vehicle.rotation * right.camera_from_vehicle.rotation.inverse();
  if (dq.angularDistance(Eigen::Quaterniond::Identity()) > 1e-6)
    JANUS_INPUT_ERROR(files << ": not a rectified pair (the cameras are rotated relative to each other)");
  // The right camera's centre in the left camera's frame.
  const Pose left_from_right = left.camera_from_vehicle * right.camera_from_vehicle.Inverse();
  const Eigen::Vector3d c = left_from_right.translation;
  rig.baseline_m = c.norm();
  if (!(rig.baseline_m > 0) || std::hypot(c.y(), c.z()) > 1e-6 * std::max(1.0, rig.baseline_m))
    JANUS_INPUT_ERROR(files << ": not a rectified pair (the baseline (" << c.x() << ", " << c.y()
                            << ", " << c.z() << ") m is not along the camera x axis)");
  rig.mirrored = c.x() < 0;
  rig.focal_px = left.camera.fx();
  return rig;
}

cv::Mat StereoDepth(const cv::Mat& left_bgr, const cv::Mat& right_bgr, const StereoRig& rig,
                    const StereoDepthOptions& options) {
  options.Check();
  JANUS_CHECK(left_bgr.size() == right_bgr.size() && left_bgr.type() == right_bgr.type());
  const double fb = rig.focal_px * rig.baseline_m;
  JANUS_CHECK(fb > 0);
  int num_disp = options.num_disparities;
  if (num_disp == 0) num_disp = 16 * static_cast<int>(std::ceil(fb / options.min_depth_m / 16.0));
  num_disp = std::max(16, std::min(num_disp, 16 * (left_bgr.cols / 16)));

  cv::Mat left = left_bgr, right = right_bgr;
  if (rig.mirrored) {
    cv::flip(left_bgr, left, 1);
    cv::flip(right_bgr, right, 1);
  }
  const int cn = left.channels();
  const int bs = options.block_size;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      /*minDisparity=*/0, num_disp, bs, /*P1=*/8 * cn * bs * bs, /*P2=*/32 * cn * bs * bs,
      options.disp12_max_diff, options.pre_filter_cap, options.uniqueness_ratio,
      options.speckle_window_size, options.speckle_range, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat disp16;  // CV_16S, 4 fractional bits; invalid = (minDisparity - 1) * 16
  sgbm->compute(left, right, disp16);
  if (rig.mirrored) cv::flip(disp16, disp16, 1);

  cv::Mat depth(disp16.size(), CV_32FC1, cv::Scalar(0));
  for (int r = 0; r < disp16.rows; ++r) {
    const short* d = disp16.ptr<short>(r);
    float* z = depth.ptr<float>(r);
    for (int c = 0; c < disp16.cols; ++c)
      if (d[c] > 0) z[c] = static_cast<float>(fb * 16.0 / d[c]);
  }
  return depth;
}

}  // namespace janus
