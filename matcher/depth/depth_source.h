// DepthSource: frame -> depth map in metres (CV_32FC1, 0 = no depth), selected by name.
//
//   gt        the dataset's depth (<traverse>/<camera>/depth/*.exr)
//   noisy     gt through a chain of seeded noise models (depth_noise.h)
//   stereo    OpenCV SGBM on the rectified pair <camera>, <camera>_right (stereo_depth.h)
//   external  another estimator's depth maps, one file per frame (EXR, 16-bit PNG, NPZ)
//   learned   a monocular network trained in simulation (depth_model.h) run on each frame
//
//   DepthSourceOptions options;  options.type = "noisy"; options.noisy.preset = "monocular-like";
//   auto source = DepthSource::Create(options);
//   source->Validate(dataset, "t0", "front");          // InputError before a long loop
//   cv::Mat depth = source->Depth(dataset, "t0", "front", 12);
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/yaml_fields.h"
#include "matcher/depth/depth_noise.h"
#include "matcher/depth/stereo_depth.h"

namespace janus {

class Dataset;
class YamlMap;

// Depth maps written by another estimator: <root>/<traverse>/<camera>/<frame>.<ext>
// (frame as 000042; ext exr, png or npz by format).
struct ExternalDepthOptions {
  std::string root;             // Folder of the depth maps (required).
  std::string format = "exr";   // "exr" (float metres), "png16" (uint16 x png_scale_m) or "npz".
  double png_scale_m = 1.0 / 256.0;  // Metres per PNG unit (KITTI's depth PNGs: 1/256).
  std::string npz_key = "depth";     // Array inside each .npz: H x W float32/float64 metres.
  // When a map's size differs from the camera's: false = InputError, true = resize it
  // (nearest neighbour, so no depth is invented across edges).
  bool resize = false;

  void Check() const;
  // The depth source's `external` YAML map, read and written (Describe() names the format's).
  JANUS_YAML_FIELDS(root, format, png_scale_m, npz_key, resize)
  // The file of one frame.
  std::string FramePath(const std::string& traverse, const std::string& camera, int frame) const;
};

// The learned monocular depth (`janus train depth`): the model runs on each frame's image.
struct LearnedDepthOptions {
  // Model YAML (its .pt beside it); a relative path that does not exist is looked up in the
  // janus source tree (the committed models/).
  std::string model = "models/janus-depth-v2.yaml";
  // Per-frame alignment to the dataset's gt depth (needs gt; an oracle for studying metric
  // vs up-to-scale depth): "none" (the network's metric output), "median" (scale by
  // median(gt) / median(pred), the usual single-view protocol) or "robust" (the Cauchy
  // scale-and-shift fit of evaluate-depth, analysis/depth_quality).
  std::string align = "none";
  double align_max_depth_m = 80;  // Only pixels with gt in (0, this] enter the alignment.

  void Check() const;
  // The depth source's `learned` YAML map, read and written.
  JANUS_YAML_FIELDS(model, align, align_max_depth_m)
  // `model`, or the committed model of that relative path in the janus source tree.
  std::string ResolvedModel() const;
};

struct DepthSourceOptions {
  std::string type = "gt";       // One of DepthSourceTypes(): gt, noisy, stereo, external, learned.
  DepthNoiseOptions noisy;       // Used by type "noisy".
  StereoDepthOptions stereo;     // Used by type "stereo".
  ExternalDepthOptions external; // Used by type "external".
  LearnedDepthOptions learned;   // Used by type "learned".

  void Check() const;
  // A canonical one-line description of the resolved configuration (only the fields the
  // type uses); equal descriptions give equal depth. Used as a cache key.
  std::string Describe() const;
};

// The names accepted as DepthSourceOptions::type.
const std::vector<std::string>& DepthSourceTypes();

class DepthSource {
 public:
  virtual ~DepthSource() = default;
  // Creates the source named by options.type (checked; InputError for an unknown name; for
  // "learned" the model is loaded here: InputError naming a missing or mismatched file).
  static std::unique_ptr<DepthSource> Create(const DepthSourceOptions& options);

  virtual std::string Name() const = 0;
  // Throws InputError when the source cannot give depth for (traverse, camera): missing gt
  // depth folder, no right camera, external files missing (naming the first one).
  virtual void Validate(const Dataset& dataset, const std::string& traverse,
                        const std::string& camera) const = 0;
  // Depth of one frame, the size of the camera's image. Thread-safe and deterministic.
  virtual cv::Mat Depth(const Dataset& dataset, const std::string& traverse,
                        const std::string& camera, int frame) const = 0;
};

// Reads DepthSourceOptions from YAML: type, and the maps noisy, stereo, external, learned whose keys
// are the options' field names. Errors name file:line and key.
void ReadDepthSourceOptions(YamlMap* map, DepthSourceOptions* options);
// Writes the type and its own map (every field) into the current map of `e`: reading them
// back with ReadDepthSourceOptions gives the same Describe().
void EmitDepthSourceOptions(YAML::Emitter& e, const DepthSourceOptions& options);

// Reads a depth map file by extension (.exr float metres, .png 16-bit x png_scale_m,
// .npz array `npz_key`); InputError naming the file when missing, malformed or non-finite.
cv::Mat ReadDepthFile(const std::string& path, const ExternalDepthOptions& options);

}  // namespace janus
