#include "sim/render/vtk/dataset_render.h"

#include <set>
#include <sstream>

#include "core/error.h"
#include "core/rng.h"

namespace janus::sim {

GroupPresence PresentGroupsFromInfo(const Scene& scene, const TraverseInfo& info) {
  std::set<std::string> present;
  for (const SceneObject& o : scene.objects)
    if (o.movable && !o.group.empty()) present.insert(o.group);
  auto it = info.extra.find("absent_groups");
  if (it != info.extra.end()) {
    std::stringstream ss(it->second);
    std::string g;
    while (std::getline(ss, g, ','))
      if (!g.empty()) present.erase(g);
  }
  return present;
}

uint64_t FrameNoiseSeed(const TraverseInfo& info, const std::string& camera, int frame) {
  uint64_t seed = HashString(info.name);
  auto it = info.extra.find("traverse_seed");
  if (it != info.extra.end()) {
    try {
      seed = std::stoull(it->second);
    } catch (const std::exception&) {
      JANUS_INPUT_ERROR("traverse '" << info.name << "': extra.traverse_seed = '" << it->second
                                      << "' is not an unsigned integer");
    }
  }
  return DeriveSeed(seed, "noise/" + camera + "/" + std::to_string(frame));
}

void RenderTraverse(Renderer& renderer, const Scene& scene, const TraverseRenderJob& job,
                    const DatasetWriter& writer, Progress* progress) {
  const Appearance appearance =
      Appearance::FromParams(job.info.condition_params, job.info.name + "/traverse.yaml");
  renderer.SetScene(scene, appearance, job.present);
  const int end = job.end_frame < 0 ? static_cast<int>(job.poses.size()) : job.end_frame;
  JANUS_CHECK(job.first_frame >= 0 && end <= static_cast<int>(job.poses.size()));
  for (const MountedCamera& cam : job.cameras) {
    for (int f = job.first_frame; f < end; ++f) {
      const FramePose& pose = job.poses[f];
      const Pose world_from_camera = WorldFromCamera(pose.world_from_vehicle, cam.camera_from_vehicle);
      const RenderResult r = renderer.Render(cam.camera, world_from_camera,
                                             FrameNoiseSeed(job.info, cam.name, pose.frame),
                                             &pose.world_from_vehicle);
      writer.WriteRgb(job.info.name, cam.name, pose.frame, r.rgb);
      writer.WriteDepth(job.info.name, cam.name, pose.frame, r.depth);
      writer.WriteLabels(job.info.name, cam.name, pose.frame, r.labels);
      if (progress) progress->Tick();
    }
  }
}

}  // namespace janus::sim
