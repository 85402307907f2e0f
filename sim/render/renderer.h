// Renderer: (scene, camera, pose, condition) -> rgb, depth, labels.
//
// One interface for every backend ("vtk" in sim/render/vtk/, "blender" in
// sim/render/blender/), selected by name through the registry at the end of this file.
// A renderer prepares a scene once for a condition and a set of present movable groups
// (SetScene: builds the whole pipeline), then renders any number of views (Render: only
// the camera moves), so a traverse costs one build and N cheap frames.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.h"
#include "sim/render/appearance.h"
#include "sim/scene.h"

namespace janus::sim {

struct RenderOptions {
  // Near clipping plane, metres (depth resolution is best with the largest usable value).
  double near_clip_m = 0.25;
  // Far clipping plane, metres: anything farther renders as sky (depth 0).
  double far_clip_m = 400.0;
  // Level of detail: objects smaller than 1 m and facade window panes (5 cm proud of
  // their wall) are not drawn beyond this distance, metres (0 = always drawn). Beyond it
  // they cover about a pixel; depth changes by at most the 5 cm of a pane.
  double detail_distance_m = 120.0;
  // Side of the square world tiles that geometry is batched into for frustum culling, m.
  double tile_size_m = 120.0;
  // Street lamps lit at night: the nearest `max_lamp_lights` become point lights.
  int max_lamp_lights = 6;
  // Procedural textures on (off: flat albedo, for debugging).
  bool textures = true;
  // Polygon segments of cylinders, cones and ellipsoid rings.
  int segments = 10;
  // Path-tracing samples per pixel of the rgb pass (blender backend; vtk ignores it).
  int samples = 16;

  void Check() const;
};

struct RenderResult {
  cv::Mat rgb;     // CV_8UC3, BGR (cv::imwrite order).
  cv::Mat depth;   // CV_32FC1, planar z in metres, 0 = no return (sky / beyond far clip).
  cv::Mat labels;  // CV_8UC1, SYNTHIA class ids (1 = sky).
};

// One view to render (Renderer::RenderBatch).
struct FrameRequest {
  Camera camera;
  Pose world_from_camera;                   // OpenCV camera frame.
  uint64_t noise_seed = 0;                  // Sensor noise seed of this frame.
  std::optional<Pose> world_from_vehicle;   // Places the headlights (night).
};

// Receives frame `index` of a batch as soon as it is rendered.
using FrameSink = std::function<void(size_t index, RenderResult&& result)>;

// Which movable groups are present; std::nullopt = every object.
using GroupPresence = std::optional<std::set<std::string>>;

class Renderer {
 public:
  virtual ~Renderer() = default;

  // Prepares `scene` under `condition` with the movable groups `present` (objects with
  // movable = true whose group is not in the set are left out). The scene must outlive
  // the following Render calls.
  virtual void SetScene(const Scene& scene, const Appearance& condition,
                        const GroupPresence& present = std::nullopt) = 0;

  // Renders the view of `camera` placed at `world_from_camera` (OpenCV camera frame:
  // x right, y down, z forward). `noise_seed` seeds the sensor noise of this frame.
  // `world_from_vehicle` places the vehicle's headlights (night); without it they follow
  // the camera.
  virtual RenderResult Render(const Camera& camera, const Pose& world_from_camera,
                              uint64_t noise_seed, const Pose* world_from_vehicle = nullptr) = 0;

  // Renders `frames` in order, handing each to `sink` as soon as it is done. Backends with
  // a high cost per call (blender: one process per batch) override it; by default it
  // calls Render per frame.
  virtual void RenderBatch(const std::vector<FrameRequest>& frames, const FrameSink& sink) {
    for (size_t i = 0; i < frames.size(); ++i) {
      const FrameRequest& f = frames[i];
      sink(i, Render(f.camera, f.world_from_camera, f.noise_seed,
                     f.world_from_vehicle ? &*f.world_from_vehicle : nullptr));
    }
  }

};

// A renderer backend known by name. The registry knows only the backends registered
// (sim/render/backends.h RegisterBuiltinRenderers() registers the built-in ones).
struct RendererBackend {
  // Name a configuration selects it by ("vtk", "blender"), non-empty and unique.
  std::string name;
  // Constructs the backend (it checks `options` and its own requirements).
  std::function<std::unique_ptr<Renderer>(const RenderOptions&)> create;
  // "" when the backend can render here, else why not (e.g. no X server); empty
  // function = always available.
  std::function<std::string()> unavailable_reason;
};

// Adds `backend` to the registry (thread-safe). Registering a name twice, an empty name
// or no create function is a bug: an internal check aborts.
void RegisterRenderer(RendererBackend backend);

// A registered backend by name; InputError naming the known backends otherwise.
// Whether the backend can render here is checked by its constructor, not by the registry.
std::unique_ptr<Renderer> CreateRenderer(const std::string& name, const RenderOptions& options = {});

// Names of the registered backends, in registration order.
std::vector<std::string> RendererBackends();

// "" when backend `name` can render here, else why not; InputError for an unknown name.
std::string RendererUnavailableReason(const std::string& name);

}  // namespace janus::sim
