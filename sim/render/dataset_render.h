// Rendering the frames of a traverse into the dataset layout (used by `janus generate`
// and `janus render`). Backend-independent: any Renderer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/progress.h"
#include "sim/render/renderer.h"
#include "sim/scene.h"
#include "sim/traverse.h"

namespace janus::sim {

struct TraverseRenderJob {
  TraverseInfo info;                    // traverse.yaml (condition, extra seeds/groups).
  std::vector<FramePose> poses;         // poses.csv.
  std::vector<MountedCamera> cameras;   // Cameras to render.
  GroupPresence present;                // Movable groups present (nullopt: all).
  int first_frame = 0;                  // Frames [first_frame, end_frame).
  int end_frame = -1;                   // -1: every frame.
};

// The movable groups present in a traverse as recorded in traverse.yaml
// (extra.absent_groups, comma-separated): every group of `scene` minus the absent ones.
GroupPresence PresentGroupsFromInfo(const Scene& scene, const TraverseInfo& info);

// Seed of the sensor noise of one frame of one camera, from the traverse's seed
// (extra.traverse_seed, else its name).
uint64_t FrameNoiseSeed(const TraverseInfo& info, const std::string& camera, int frame);

// The job of re-rendering `traverse` of a dataset on disk (traverse.yaml, poses.csv,
// calib.yaml of `cameras`, all cameras when empty). InputError for an unknown traverse or
// camera. `janus generate` renders through this too, so that `janus render` of the same
// dataset reproduces it byte for byte.
TraverseRenderJob ReadRenderJob(const Dataset& dataset, const Scene& scene,
                                const std::string& traverse, const std::vector<std::string>& cameras);

// Renders every requested frame of every camera of `job` and writes rgb/depth/labels
// atomically through `writer`. Ticks `progress` once per frame and camera.
void RenderTraverse(Renderer& renderer, const Scene& scene, const TraverseRenderJob& job,
                    const DatasetWriter& writer, Progress* progress);

// Writes a generated dataset into `folder`: world/scene.json, every traverse's
// traverse.yaml, poses.csv and calib.yaml, dataset.yaml (`info` with its traverse list
// filled from `plans`), then, when `renderer` is not null, renders every frame of every
// camera from what was written (as `janus render` does, so re-rendering reproduces it
// byte for byte), with a progress line. Used by `janus generate` and `janus paper`.
void WriteGeneratedDataset(const Scene& scene, const std::vector<TraversePlan>& plans,
                           DatasetInfo info, const std::filesystem::path& folder,
                           Renderer* renderer);

}  // namespace janus::sim
