#include "sim/render/dataset_render.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/rng.h"

namespace janus::sim {

GroupPresence PresentGroupsFromInfo(const Scene& scene, const TraverseInfo& info) {
  std::set<std::string> present;
  for (const SceneObject& o : scene.objects)
    if (o.movable && !o.group.empty()) present.insert(o.group);
  auto it = info.extra.find("absent_groups");
  if (it != info.extra.end()) {
    for (const std::string& g : SplitFields(it->second))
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

TraverseRenderJob ReadRenderJob(const Dataset& dataset, const Scene& scene,
                                const std::string& traverse, const std::vector<std::string>& cameras) {
  if (!dataset.HasTraverse(traverse))
    JANUS_INPUT_ERROR(dataset.root().string() << ": no traverse '" << traverse << "' (see dataset.yaml)");
  TraverseRenderJob job;
  job.info = dataset.ReadTraverse(traverse);
  job.poses = dataset.ReadPoses(traverse);
  for (const std::string& c : cameras.empty() ? job.info.cameras : cameras) {
    if (std::find(job.info.cameras.begin(), job.info.cameras.end(), c) == job.info.cameras.end())
      JANUS_INPUT_ERROR(dataset.root().string() << "/" << traverse << ": no camera '" << c
                                                << "' (see traverse.yaml)");
    job.cameras.push_back(dataset.ReadCalib(traverse, c));
  }
  job.present = PresentGroupsFromInfo(scene, job.info);
  Appearance::FromParams(job.info.condition_params, traverse + "/traverse.yaml");  // Validates.
  job.first_frame = 0;
  job.end_frame = static_cast<int>(job.poses.size());
  return job;
}

void RenderTraverse(Renderer& renderer, const Scene& scene, const TraverseRenderJob& job,
                    const DatasetWriter& writer, Progress* progress) {
  const Appearance appearance =
      Appearance::FromParams(job.info.condition_params, job.info.name + "/traverse.yaml");
  renderer.SetScene(scene, appearance, job.present);
  const int end = job.end_frame < 0 ? static_cast<int>(job.poses.size()) : job.end_frame;
  JANUS_CHECK(job.first_frame >= 0 && end <= static_cast<int>(job.poses.size()));
  // One batch per traverse (a backend may render it in one go), camera by camera.
  std::vector<FrameRequest> requests;
  std::vector<std::pair<const MountedCamera*, int>> targets;  // (camera, frame number).
  for (const MountedCamera& cam : job.cameras) {
    for (int f = job.first_frame; f < end; ++f) {
      const FramePose& pose = job.poses[f];
      FrameRequest request;
      request.camera = cam.camera;
      request.world_from_camera = WorldFromCamera(pose.world_from_vehicle, cam.camera_from_vehicle);
      request.noise_seed = FrameNoiseSeed(job.info, cam.name, pose.frame);
      request.world_from_vehicle = pose.world_from_vehicle;
      requests.push_back(request);
      targets.push_back({&cam, pose.frame});
    }
  }
  renderer.RenderBatch(requests, [&](size_t i, RenderResult&& r) {
    const std::string& camera = targets[i].first->name;
    const int frame = targets[i].second;
    writer.WriteRgb(job.info.name, camera, frame, r.rgb);
    writer.WriteDepth(job.info.name, camera, frame, r.depth);
    writer.WriteLabels(job.info.name, camera, frame, r.labels);
    if (progress) progress->Tick();
  });
}

void WriteGeneratedDataset(const Scene& scene, const std::vector<TraversePlan>& plans,
                           DatasetInfo info, const std::filesystem::path& folder,
                           Renderer* renderer) {
  WriteScene((folder / "world" / "scene.json").string(), scene);
  DatasetWriter writer(folder);
  info.traverses.clear();
  long total_frames = 0;
  for (const auto& p : plans) {
    info.traverses.push_back(p.info.name);
    writer.WriteTraverse(p.info);
    writer.WritePoses(p.info.name, p.poses);
    for (const MountedCamera& cam : p.cameras) writer.WriteCalib(p.info.name, cam);
    total_frames += static_cast<long>(p.poses.size() * p.cameras.size());
  }
  writer.WriteInfo(info);
  if (!renderer) return;
  const Dataset dataset = Dataset::Open(folder);
  const Scene written = ReadScene((folder / "world" / "scene.json").string());
  Progress progress("render", total_frames);
  for (const auto& p : plans) {
    const TraverseRenderJob job = ReadRenderJob(dataset, written, p.info.name, {});
    RenderTraverse(*renderer, written, job, writer, &progress);
  }
  progress.Finish();
}

}  // namespace janus::sim
