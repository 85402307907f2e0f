#include "sim/render/dataset_render.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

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

namespace {

// A bounded queue of rendered frames and the one thread that writes them. Push blocks
// while `kMaxQueued` frames wait; the first write error is rethrown by the next Push or by
// Finish (no frame is written after it).
class FrameWriteQueue {
 public:
  using WriteFn = std::function<void(size_t, RenderResult&&)>;
  explicit FrameWriteQueue(WriteFn write) : write_(std::move(write)), thread_([this] { Run(); }) {}
  ~FrameWriteQueue() {
    // After an exception in the renderer: the frames it handed over are still written (as
    // without the queue); a write error then is dropped, the renderer's exception wins.
    Finish(/*rethrow=*/false);
  }
  void Push(size_t i, RenderResult&& r) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return queue_.size() < kMaxQueued || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.emplace_back(i, std::move(r));
    ready_.notify_one();
  }
  // Writes what is queued, stops the thread, rethrows the first write error.
  void Finish(bool rethrow = true) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      ready_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    if (rethrow && error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr size_t kMaxQueued = 4;
  void Run() {
    for (;;) {
      std::pair<size_t, RenderResult> item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_one();
      }
      try {
        write_(item.first, std::move(item.second));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
        queue_.clear();
        space_.notify_all();
        return;
      }
    }
  }

  WriteFn write_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<std::pair<size_t, RenderResult>> queue_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // Last: started once the members it uses exist.
};

}  // namespace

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
  // Encoding and writing a frame (PNG, EXR, PNG, each fsync'ed) costs about as much as
  // rendering it: one writer thread does it while the renderer draws the next frames.
  // Files are the same whatever the interleaving (each is written atomically on its own).
  FrameWriteQueue queue([&](size_t i, RenderResult&& r) {
    const std::string& camera = targets[i].first->name;
    const int frame = targets[i].second;
    writer.WriteRgb(job.info.name, camera, frame, r.rgb);
    writer.WriteDepth(job.info.name, camera, frame, r.depth);
    writer.WriteLabels(job.info.name, camera, frame, r.labels);
    if (progress) progress->Tick();
  });
  renderer.RenderBatch(requests, [&](size_t i, RenderResult&& r) { queue.Push(i, std::move(r)); });
  queue.Finish();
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
