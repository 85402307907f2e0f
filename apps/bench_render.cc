// janus bench render: frames per second of rgb + depth + labels, per camera.
//
//   janus bench render [--world scenes/default.yaml] [--width W --height H] [--frames N]
//                      [--condition overcast_summer] [--camera front]
//
// Renders N consecutive frames of the first traverse's camera (default: the front camera
// of a forward traverse of the default world) at 320x240 and 640x480 (or only W x H), after
// one warm-up frame, and prints frames per second. Nothing is written to disk.
//
//   janus bench render --renderer blender [--samples 16] [--frames 6] [--width W --height H]
//
// Blender (Cycles, CPU): renders one frame in one Blender process and N frames in another
// (default 6, 320x240, 16 samples) and prints seconds per frame (from the difference) and
// the start + scene build cost per process.
#include <chrono>
#include <cstdio>
#include <ctime>

#include "analysis/covisibility.h"
#include "apps/commands.h"
#include "core/error.h"
#include "sim/condition.h"
#include "sim/render/blender/blender_renderer.h"
#include "sim/render/renderer.h"
#include "sim/render/vtk/vtk_renderer.h"
#include "sim/traverse.h"
#include "sim/world.h"
#include "sim/world_options.h"

namespace janus::apps {
namespace {

struct BenchRenderArgs {
  std::string world;           // "" = built-in defaults (WorldOptions{}).
  int width = 0, height = 0;   // 0: 320x240 and 640x480.
  int frames = 60;
  std::string condition = "overcast_summer";
  std::string camera = "front";
  sim::RenderOptions render;   // Renderer options (far clip, tile size, ...).
  std::string renderer = "vtk";
  bool frames_given = false;   // --frames on the command line (blender defaults to 6).
};

// Seconds per frame of the Blender backend: a batch of one frame and a batch of N frames
// (one Blender process each); the difference gives the cost per frame without Blender's
// start and scene build.
void RunBenchBlender(const BenchRenderArgs& args, const sim::Scene& scene, const sim::TraversePlan& plan,
                     const MountedCamera& mounted, const sim::RigOptions& rig) {
  const int n = args.frames_given ? args.frames : 6;
  if (n < 2) JANUS_INPUT_ERROR("--frames = " << n << ": violated constraint frames >= 2 (blender)");
  const int w = args.width > 0 ? args.width : 320, h = args.height > 0 ? args.height : 240;
  sim::BlenderRenderer renderer(args.render);
  renderer.SetScene(scene, sim::Appearance::FromParams(plan.info.condition_params), plan.present_groups);
  const Camera cam = Camera::FromHorizontalFov(w, h, rig.hfov_deg);
  auto batch = [&](int count) {
    std::vector<sim::FrameRequest> frames;
    for (int i = 0; i < count; ++i) {
      const FramePose& p = plan.poses[(i + 1) % plan.poses.size()];
      sim::FrameRequest f;
      f.camera = cam;
      f.world_from_camera = WorldFromCamera(p.world_from_vehicle, mounted.camera_from_vehicle);
      f.noise_seed = static_cast<uint64_t>(i);
      frames.push_back(f);
    }
    renderer.RenderBatch(frames, [](size_t, sim::RenderResult&&) {});
    return renderer.last_batch().total_s;
  };
  std::printf("bench render (blender, Cycles CPU): world %zu objects; condition %s, camera %s, %dx%d, %d samples\n",
              scene.objects.size(), args.condition.c_str(), args.camera.c_str(), w, h, args.render.samples);
  const double one = batch(1);
  const double many = batch(n);
  const double per_frame = (many - one) / (n - 1);
  std::printf("%dx%d: %.2f s per frame (%d samples; rgb + depth + labels, one camera); "
              "Blender start + scene build %.2f s per process; a batch of %d frames took %.1f s (%.2f s per frame)\n",
              w, h, per_frame, args.render.samples, one - per_frame, n, many, many / n);
}

void RunBenchRender(const BenchRenderArgs& args) {
  if (args.frames < 1) JANUS_INPUT_ERROR("--frames = " << args.frames << ": violated constraint frames >= 1");
  if ((args.width > 0) != (args.height > 0) || args.width < 0 || args.height < 0)
    JANUS_INPUT_ERROR("--width/--height: give both, positive");
  sim::WorldOptions world;
  sim::RigOptions rig;
  sim::TraverseOptions traverse;
  if (!args.world.empty()) {
    const sim::WorldSpec spec = sim::LoadWorldSpec(args.world);
    world = spec.world;
    rig = spec.rig;
    if (!spec.traverses.empty()) traverse = spec.traverses.front();
  }
  traverse.condition = sim::ConditionSpec();
  traverse.condition.preset = args.condition;
  traverse.condition.Resolve();  // Validates the preset name.
  const sim::Scene scene = sim::GenerateWorld(world);
  const sim::TraversePlan plan = sim::PlanTraverse(scene, traverse, rig);
  const MountedCamera* mounted = nullptr;
  for (const auto& c : plan.cameras)
    if (c.name == args.camera) mounted = &c;
  if (!mounted) JANUS_INPUT_ERROR("--camera '" << args.camera << "': not in the rig");
  if (args.renderer == "blender") return RunBenchBlender(args, scene, plan, *mounted, rig);
  if (args.renderer != "vtk") JANUS_INPUT_ERROR("--renderer '" << args.renderer << "': expected vtk or blender");
  std::vector<std::pair<int, int>> sizes = {{320, 240}, {640, 480}};
  if (args.width > 0) sizes = {{args.width, args.height}};

  args.render.Check();
  sim::VtkRenderer renderer{args.render};
  const auto t_build = std::chrono::steady_clock::now();
  renderer.SetScene(scene, sim::Appearance::FromParams(plan.info.condition_params), plan.present_groups);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build).count();
  std::printf("bench render: world %zu objects, %ld triangles in %d batches; scene build %.2f s\n",
              scene.objects.size(), renderer.num_triangles(), renderer.num_actors(), build_s);
  std::printf("condition %s, camera %s, %d frames of %zu (%.1f m spacing)\n", args.condition.c_str(),
              args.camera.c_str(), args.frames, plan.poses.size(), plan.info.frame_spacing_m);
  for (const auto& [w, h] : sizes) {
    const Camera cam = Camera::FromHorizontalFov(w, h, rig.hfov_deg);
    auto view = [&](int i) {
      const FramePose& p = plan.poses[i % plan.poses.size()];
      return WorldFromCamera(p.world_from_vehicle, mounted->camera_from_vehicle);
    };
    renderer.Render(cam, view(0), 0);  // Warm-up: window resize, shader compilation, uploads.
    const sim::VtkRenderer::StageTimes before = renderer.stage_times();
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < args.frames; ++i) renderer.Render(cam, view(i + 1), i);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const sim::VtkRenderer::StageTimes& after = renderer.stage_times();
    const double k = 1000.0 / args.frames;
    std::printf("%dx%d: %.1f fps (%.1f ms per frame: rgb + depth + labels, one camera; process CPU %.1f ms per frame)\n",
                w, h, args.frames / s, 1000.0 * s / args.frames, 1000.0 * cpu / args.frames);
    std::printf("  stages, ms per frame: render %.1f, read rgba + z %.1f, unpack rgb/labels/depth %.1f, post-process %.1f\n",
                k * (after.render - before.render), k * (after.read - before.read),
                k * (after.unpack - before.unpack), k * (after.post - before.post));
  }
}

struct CovisibilityStudyArgs {
  std::string dataset;
  std::string query = "query_summer", query_camera = "front";
  std::string reference = "reference", reference_camera = "rear";
  CovisibilityProfileOptions options;
};

// Mean ground-truth covisibility against the reference offset (docs/sim.md).
void RunCovisibilityStudy(CovisibilityStudyArgs args) {
  const Dataset dataset = Dataset::Open(args.dataset);
  for (const auto& t : {args.query, args.reference})
    if (!dataset.HasTraverse(t)) JANUS_INPUT_ERROR(args.dataset << ": no traverse '" << t << "'");
  const CovisibilityProfile p = ComputeCovisibilityProfile(dataset, args.query, args.query_camera,
                                                           args.reference, args.reference_camera, args.options);
  std::printf("covisibility of %s/%s in %s/%s (offset = reference distance - query distance, m)\n",
              args.query.c_str(), args.query_camera.c_str(), args.reference.c_str(),
              args.reference_camera.c_str());
  std::printf("offset_m,mean_covisibility,pairs\n");
  for (size_t k = 0; k < p.offsets_m.size(); ++k)
    std::printf("%.1f,%.4f,%d\n", p.offsets_m[k], p.mean[k], p.pairs[k]);
  std::printf("peak: %.4f at offset %.1f m\n", p.peak, p.peak_offset_m);
}

}  // namespace

void RegisterBenchRender(CLI::App* bench) {
  {
    CLI::App* cmd = bench->add_subcommand(
        "covisibility", "Study: mean ground-truth covisibility of a query camera vs the reference offset");
    auto a = std::make_shared<CovisibilityStudyArgs>();
    a->options.query_stride = 2;
    a->options.covisibility.stride = 2;
    cmd->add_option("dataset", a->dataset, "Dataset folder")->required();
    cmd->add_option("--query", a->query, "Query traverse (default query_summer)");
    cmd->add_option("--query-camera", a->query_camera, "Query camera (default front)");
    cmd->add_option("--reference", a->reference, "Reference traverse (default reference)");
    cmd->add_option("--reference-camera", a->reference_camera, "Reference camera (default rear)");
    cmd->add_option("--min-offset", a->options.min_offset_m, "Smallest offset, m (default -40)");
    cmd->add_option("--max-offset", a->options.max_offset_m, "Largest offset, m (default 100)");
    cmd->add_option("--step", a->options.step_m, "Offset step, m (default 4)");
    cmd->add_option("--query-stride", a->options.query_stride, "Every n-th query frame (default 2)");
    cmd->add_option("--pixel-stride", a->options.covisibility.stride, "Every n-th pixel (default 2)");
    cmd->callback([a] { RunCovisibilityStudy(*a); });
  }
  CLI::App* cmd = bench->add_subcommand("render", "Benchmark: rendering frames per second (rgb + depth + labels)");
  auto args = std::make_shared<BenchRenderArgs>();
  cmd->add_option("--world", args->world, "World YAML (default: built-in default world)");
  cmd->add_option("--width", args->width, "Image width (default: 320 and 640)");
  cmd->add_option("--height", args->height, "Image height (default: 240 and 480)");
  cmd->add_option("--frames", args->frames, "Frames per resolution (default 60)");
  cmd->add_option("--condition", args->condition, "Condition preset (default overcast_summer)");
  cmd->add_option("--camera", args->camera, "Camera of the rig (default front)");
  cmd->add_option("--far-clip", args->render.far_clip_m, "Far clipping plane, m (RenderOptions)");
  cmd->add_option("--tile-size", args->render.tile_size_m, "Batching tile size, m (RenderOptions)");
  cmd->add_option("--detail-distance", args->render.detail_distance_m, "Level-of-detail distance, m (RenderOptions)");
  cmd->add_option("--segments", args->render.segments, "Segments of round shapes (RenderOptions)");
  cmd->add_flag("!--no-textures", args->render.textures, "Flat albedo, no textures");
  cmd->add_option("--renderer", args->renderer, "Backend: vtk (default) or blender (seconds per frame)");
  cmd->add_option("--samples", args->render.samples, "Path-tracing samples per pixel (blender; default 16)");
  cmd->callback([args, cmd] {
    args->frames_given = cmd->count("--frames") > 0;
    RunBenchRender(*args);
  });
}

}  // namespace janus::apps
