// janus generate: Build a world from a world YAML, drive its traverses and render them.
//
//   janus generate scenes/tiny.yaml -o /data/tiny [--seed N] [--renderer vtk] [--no-render]
//
// Everything is validated (world YAML, presets, alpha, spacing, route length, output
// folder) before anything is written: bad input exits 2 with nothing on disk.
#include <chrono>
#include <filesystem>

#include "apps/commands.h"
#include "core/version.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "sim/render/backends.h"
#include "sim/render/dataset_render.h"
#include "sim/render/renderer.h"
#include "sim/traverse.h"
#include "sim/world.h"
#include "sim/world_options.h"

namespace fs = std::filesystem;

namespace janus::apps {
namespace {

struct GenerateArgs {
  std::string world_yaml;
  std::string output;
  long long seed = -1;          // -1: the world YAML's seed.
  std::string renderer = "vtk";
  bool no_render = false;
  bool overwrite = false;
};

void RunGenerate(const GenerateArgs& args) {
  // 1. Validate everything.
  sim::WorldSpec spec = sim::LoadWorldSpec(args.world_yaml);
  if (args.seed >= 0) spec.world.seed = static_cast<uint64_t>(args.seed);
  sim::RegisterBuiltinRenderers();
  const auto backends = sim::RendererBackends();
  if (std::find(backends.begin(), backends.end(), args.renderer) == backends.end()) {
    std::string known;
    for (const std::string& b : backends) known += (known.empty() ? "" : ", ") + b;
    JANUS_INPUT_ERROR("--renderer '" << args.renderer << "': unknown renderer (known: " << known << ")");
  }
  if (spec.traverses.empty())
    JANUS_INPUT_ERROR(args.world_yaml << ": key 'traverses': the world has no traverses. "
                                         "Violated constraint: at least one traverse");
  const fs::path out(args.output);
  if (fs::exists(out) && !fs::is_directory(out))
    JANUS_INPUT_ERROR(out.string() << ": exists and is not a folder");
  if (fs::is_directory(out) && !fs::is_empty(out) && !args.overwrite)
    JANUS_INPUT_ERROR(out.string() << ": folder exists and is not empty (use --overwrite)");
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Scene scene = sim::GenerateWorld(spec.world);
  std::vector<sim::TraversePlan> plans;
  long total_frames = 0;
  for (const sim::TraverseOptions& t : spec.traverses) {
    plans.push_back(sim::PlanTraverse(scene, t, spec.rig));
    total_frames += static_cast<long>(plans.back().poses.size() * plans.back().cameras.size());
  }
  std::unique_ptr<sim::Renderer> renderer;
  if (!args.no_render) renderer = sim::CreateRenderer(args.renderer);  // Checks the X server.

  // 2. Write the world and the traverses, then render from what was written.
  DatasetInfo info;
  info.name = fs::path(args.world_yaml).stem().string();
  info.generator = "janus generate";
  info.generator_version = kVersion;
  info.seed = spec.world.seed;
  JANUS_LOG_INFO("generate: world of {} objects, {} lights; {} traverses, {} frames to render",
                 scene.objects.size(), scene.lights.size(), plans.size(), total_frames);
  // A failed generate into a fresh folder removes what it made (nothing partial is left
  // to be mistaken for a dataset); a killed one cannot, and is redone with --overwrite.
  const bool fresh = !fs::exists(out) || fs::is_empty(out);
  try {
    sim::WriteGeneratedDataset(scene, plans, info, out, renderer.get());
  } catch (...) {
    if (fresh) {
      std::error_code ec;
      fs::remove_all(out, ec);
      JANUS_LOG_INFO("generate: failed; removed the partial {}", out.string());
    }
    throw;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  JANUS_LOG_INFO("generate: wrote {} in {:.1f} s", out.string(), s);
}

}  // namespace

void RegisterGenerate(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "generate", "Build a world from a world YAML, drive its traverses and render them");
  auto args = std::make_shared<GenerateArgs>();
  cmd->add_option("world", args->world_yaml, "World YAML (scenes/tiny.yaml, scenes/default.yaml)")
      ->required();
  cmd->add_option("-o,--output", args->output, "Output dataset folder (must be empty or absent)")
      ->required();
  cmd->add_option("--seed", args->seed, "Override the world seed");
  cmd->add_option("--renderer", args->renderer, "Rendering backend (vtk)");
  cmd->add_flag("--no-render", args->no_render, "Write world, poses and calibration only");
  cmd->add_flag("--overwrite", args->overwrite, "Allow a non-empty output folder");
  cmd->callback([args] { RunGenerate(*args); });
}

}  // namespace janus::apps
