// Depth from a rectified stereo pair with OpenCV's semi-global matching (3-way mode):
// depth = f * b / disparity (Garg et al., ICRA 2019, Sec. IV uses the same relation for
// its stereo depth). Invalid disparities give no depth (0).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/yaml_fields.h"

namespace janus {

class Dataset;

struct StereoDepthOptions {
  // The right camera of camera C is the folder C + right_suffix (front -> front_right).
  std::string right_suffix = "_right";
  // Nearest depth searched, metres; with num_disparities = 0 it sets the disparity range
  // to f b / min_depth_m rounded up to a multiple of 16.
  double min_depth_m = 2.0;
  int num_disparities = 0;      // Disparity range, a multiple of 16 (0 = from min_depth_m).
  int block_size = 5;           // Matched block size, odd, >= 1.
  int uniqueness_ratio = 10;    // Percent margin of the best cost over the second best.
  int speckle_window_size = 100;  // Max size of disparity speckles removed (0 = off).
  int speckle_range = 2;        // Max disparity variation within a speckle, pixels.
  int disp12_max_diff = 1;      // Left-right consistency tolerance, pixels (< 0 = off).
  int pre_filter_cap = 63;      // Truncation of the prefiltered image derivatives.

  void Check() const;
  // The depth source's `stereo` YAML map (read and written) and its Describe() key, in this order.
  JANUS_YAML_FIELDS(right_suffix, min_depth_m, num_disparities, block_size, uniqueness_ratio,
                    speckle_window_size, speckle_range, disp12_max_diff, pre_filter_cap)
};

// The geometry of a rectified pair as read from the two calib.yaml files.
struct StereoRig {
  std::string left_camera;   // The camera whose depth is computed.
  std::string right_camera;  // Its partner.
  double focal_px = 0;       // fx of the left camera.
  double baseline_m = 0;     // Distance between the two camera centres.
  // True when the partner sits at -x of the left camera (to its left in the image):
  // both images are mirrored so that SGBM sees a standard left/right pair.
  bool mirrored = false;
};

// Reads and checks the pair for (traverse, camera): InputError naming the missing camera
// folder when there is no right camera, or naming the calib files when the pair is not
// rectified (different K or size, rotated cameras, baseline not along the image x axis).
StereoRig ResolveStereoRig(const Dataset& dataset, const std::string& traverse,
                           const std::string& camera, const StereoDepthOptions& options);

// Depth of the left image (CV_32FC1 metres, 0 = invalid) from a rectified pair.
cv::Mat StereoDepth(const cv::Mat& left_bgr, const cv::Mat& right_bgr, const StereoRig& rig,
                    const StereoDepthOptions& options);

}  // namespace janus
