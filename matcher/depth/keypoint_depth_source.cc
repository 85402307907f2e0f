#include "matcher/depth/keypoint_depth_source.h"

#include "core/dataset.h"
#include "core/error.h"
#include "matcher/parallel.h"

namespace janus {

void SetKeypointDepths(const DepthSource& source, const KeypointDepthOptions& options,
                       int threads, MatchTraverse* t) {
  if (!t->dataset)
    JANUS_INPUT_ERROR(t->name << ": depth source '" << source.Name()
                              << "' needs a dataset traverse (this one has no dataset)");
  JANUS_CHECK(t->keypoints.size() == t->tensors.size());
  source.Validate(*t->dataset, t->traverse, t->camera);
  const Camera camera = t->dataset->ReadCalib(t->traverse, t->camera).camera;
  const int n = t->num_frames();
  std::vector<std::vector<float>> depth(n);
  ParallelFor(n, threads, [&](long f) {
    const int fi = static_cast<int>(f);
    const cv::Mat d = source.Depth(*t->dataset, t->traverse, t->camera, fi);
    depth[f] = KeypointDepths(t->keypoints[f], d, options,
                              t->name + " frame " + std::to_string(fi) + " (depth source " +
                                  source.Name() + ")",
                              cv::Size(camera.width, camera.height));
  });
  t->keypoint_depth_m = std::move(depth);
}

}  // namespace janus
