// janus render: Re-render a dataset (a traverse, a camera, a frame range) from
// world/scene.json, traverse.yaml, poses.csv and calib.yaml.
//
//   janus render DIR [--traverse T]... [--camera C]... [--frames a:b]
//                    [--renderer vtk|blender] [--samples N]
//
// --frames a:b renders frames a <= f < b (either end may be omitted: "10:", ":5").
// --renderer blender renders with Blender's Cycles (sim/render/blender; one Blender
// process per traverse, --samples path-tracing samples per pixel).
#include <filesystem>

#include "apps/commands.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "sim/render/backends.h"
#include "sim/render/dataset_render.h"
#include "sim/render/renderer.h"
#include "sim/scene.h"

namespace fs = std::filesystem;

namespace janus::apps {
namespace {

struct RenderArgs {
  std::string dataset;
  std::vector<std::string> traverses;  // Empty: all.
  std::vector<std::string> cameras;    // Empty: all of each traverse.
  std::string frames;                  // "a:b", "" = all.
  std::string renderer = "vtk";
  int samples = 16;                    // Path-tracing samples per pixel (blender).
};

// Parses "a:b" into [first, end) for a traverse of n frames.
std::pair<int, int> ParseFrames(const std::string& spec, int n, const std::string& traverse) {
  if (spec.empty()) return {0, n};
  const auto colon = spec.find(':');
  if (colon == std::string::npos)
    JANUS_INPUT_ERROR("--frames '" << spec << "': expected a:b (frames a <= f < b)");
  auto parse = [&](const std::string& s, int def) {
    if (s.empty()) return def;
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size()) JANUS_INPUT_ERROR("--frames '" << spec << "': '" << s << "' is not an integer");
    return v;
  };
  const int a = parse(spec.substr(0, colon), 0), b = parse(spec.substr(colon + 1), n);
  if (a < 0 || b > n || a >= b)
    JANUS_INPUT_ERROR("--frames '" << spec << "': traverse '" << traverse << "' has frames 0:" << n
                                   << "; violated constraint 0 <= a < b <= " << n);
  return {a, b};
}

void RunRender(const RenderArgs& args) {
  const Dataset dataset = Dataset::Open(args.dataset);
  const sim::Scene scene = sim::ReadScene(dataset.root() / "world" / "scene.json");
  std::vector<std::string> traverses = args.traverses.empty() ? dataset.info().traverses : args.traverses;
  std::vector<sim::TraverseRenderJob> jobs;
  long total = 0;
  for (const std::string& t : traverses) {
    sim::TraverseRenderJob job = sim::ReadRenderJob(dataset, scene, t, args.cameras);
    std::tie(job.first_frame, job.end_frame) =
        ParseFrames(args.frames, static_cast<int>(job.poses.size()), t);
    total += static_cast<long>(job.cameras.size()) * (job.end_frame - job.first_frame);
    jobs.push_back(std::move(job));
  }
  sim::RenderOptions options;
  options.samples = args.samples;
  sim::RegisterBuiltinRenderers();
  auto renderer = sim::CreateRenderer(args.renderer, options);
  DatasetWriter writer(dataset.root());
  Progress progress("render", total);
  for (const auto& job : jobs) sim::RenderTraverse(*renderer, scene, job, writer, &progress);
  progress.Finish();
  JANUS_LOG_INFO("render: {} frames written under {}", total, dataset.root().string());
}

}  // namespace

void RegisterRender(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("render", "Re-render a dataset (a traverse, a camera, a frame range)");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("dataset", args->dataset, "Dataset folder written by janus generate")->required();
  cmd->add_option("--traverse", args->traverses, "Traverse to render (repeatable; default all)");
  cmd->add_option("--camera", args->cameras, "Camera to render (repeatable; default all)");
  cmd->add_option("--frames", args->frames, "Frame range a:b (a <= frame < b; default all)");
  cmd->add_option("--renderer", args->renderer, "Rendering backend (vtk, blender)");
  cmd->add_option("--samples", args->samples, "Path-tracing samples per pixel (blender; default 16)");
  cmd->callback([args] { RunRender(*args); });
}

}  // namespace janus::apps
