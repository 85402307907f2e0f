// The Blender backend: photoreal Cycles (CPU) rendering of the same scenes as VTK.
//
// Blender runs as a child process (Debian's blender 3.4: `blender -b --factory-startup
// --python render_scene.py -- JOB.json`), one process per batch of frames: janus writes
// the job (scene.json, the condition, the present movable groups, the frames with K, size
// and pose), the fixed script sim/render/blender/render_scene.py builds the scene once,
// renders every frame into two multilayer OpenEXR files (Combined with
// RenderOptions::samples samples; planar depth and object index from one sample through
// each pixel centre) and prints a progress line per frame; janus reads the EXRs back into
// rgb (sRGB, then the VTK post-process without fog: Blender renders the fog), depth
// (planar z, 0 beyond far_clip_m or on sky) and labels (class ids, 1 = sky).
//
// Environment: JANUS_BLENDER overrides the blender executable (default `blender` on
// PATH), JANUS_BLENDER_SCRIPT the script (default: the source tree's copy).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/render/renderer.h"

namespace janus::sim {

// The "appearance" object of the Blender job: every Appearance field under its name (colours
// as [r, g, b]), read by render_scene.py (tests/sim/appearance_test.cc checks that every
// condition parameter reaches it).
std::string BlenderAppearanceJson(const Appearance& appearance);

struct BlenderOptions {
  // Light bounces of the rgb pass (Cycles max_bounces), >= 0.
  int max_bounces = 4;
  // Cycles render threads, 0 = every core.
  int threads = 0;
  // Seed of Cycles' sampling pattern (same seed + job => same image).
  int seed = 0;
  // Lines of Blender's stderr quoted in an error message.
  int error_tail_lines = 20;

  void Check() const;
};

class BlenderRenderer : public Renderer {
 public:
  BlenderRenderer(const RenderOptions& options, const BlenderOptions& blender = {});
  ~BlenderRenderer() override;

  void SetScene(const Scene& scene, const Appearance& condition,
                const GroupPresence& present = std::nullopt) override;
  // One frame: a batch of one (a whole Blender start and scene build; use RenderBatch).
  RenderResult Render(const Camera& camera, const Pose& world_from_camera, uint64_t noise_seed,
                      const Pose* world_from_vehicle = nullptr) override;
  // Every frame in one Blender process. On failure (Blender missing, exiting non-zero,
  // or a frame missing) throws janus::Failure with the tail of Blender's stderr; frames
  // already handed to `sink` are complete.
  void RenderBatch(const std::vector<FrameRequest>& frames, const FrameSink& sink) override;

  // The last batch: wall seconds from writing the job to the last frame converted,
  // Blender's start and scene build included.
  struct BatchTimes {
    double total_s = 0;
    int frames = 0;
  };
  const BatchTimes& last_batch() const { return last_batch_; }

 private:
  RenderOptions options_;
  BlenderOptions blender_;
  std::string scene_json_;  // Canonical scene.json of the current scene.
  Appearance appearance_;
  GroupPresence present_;
  bool has_scene_ = false;
  BatchTimes last_batch_;
};

// Registers this backend as "blender" (sim/render/renderer.h); called once by
// RegisterBuiltinRenderers() (sim/render/backends.h).
void RegisterBlenderRenderer();

// "" when the blender executable (BlenderExecutable()) is found, else why not.
std::string BlenderUnavailableReason();

// The executable and script the backend runs (after the environment overrides).
std::string BlenderExecutable();
std::filesystem::path BlenderScriptPath();

// Every channel of an OpenEXR file (multilayer: "ViewLayer.Depth.Z", ...) as CV_32FC1,
// row 0 at the top. InputError when the file is missing or unreadable.
std::map<std::string, cv::Mat> ReadExrChannels(const std::filesystem::path& path);

// Converts Blender's two EXRs of a frame into a RenderResult: `rgb_exr` (Combined, linear)
// and `data_exr` (Depth.Z planar metres, IndexOB = class id + 1). Depth beyond `far_clip_m`
// or without a hit becomes 0 and its label sky (1). The VTK post-process (exposure, haze,
// rain streaks, sensor noise seeded by `noise_seed`; no fog) is applied to the rgb.
RenderResult ConvertBlenderFrame(const std::filesystem::path& rgb_exr, const std::filesystem::path& data_exr,
                                 const Appearance& appearance, const Camera& camera, double far_clip_m,
                                 uint64_t noise_seed);

}  // namespace janus::sim
