// Keypoint depths of a MatchTraverse from any DepthSource (gt, noisy, stereo, external):
// the bridge between the depth sources and seq2single's depth[f][k] table.
//
//   auto source = DepthSource::Create(depth_options);
//   SetKeypointDepths(*source, KeypointDepthOptions(), /*threads=*/0, &loaded->match);
#pragma once

#include "matcher/depth/depth_source.h"
#include "matcher/keypoints.h"
#include "matcher/place_matcher.h"

namespace janus {

// Replaces traverse->keypoint_depth_m with, for every frame f and channel k, the depth of
// `source` at keypoint k's pixel (KeypointPixel). Needs traverse->dataset, traverse and
// camera (InputError otherwise) and computed keypoints; calls source.Validate first. Frames
// run in parallel (threads: 0 = all cores); the result does not depend on the thread count.
void SetKeypointDepths(const DepthSource& source, const KeypointDepthOptions& options,
                       int threads, MatchTraverse* traverse);

}  // namespace janus
