// janus paper: the main job. Generates the scale's world and runs the seven presets (five
// figures of the paper and two janus extensions), writing <output>/index.html.
//
//   janus paper [--scale tiny|default|full|heldout|heldout2|heldout3] [-o out/paper] [--preset NAME ...] [--threads N]
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/safe_path.h"
#include "experiments/paper.h"

namespace janus::apps {

void RegisterPaper(CLI::App* app) {
  auto options = std::make_shared<experiments::PaperOptions>();
  CLI::App* cmd = app->add_subcommand(
      "paper", "Reproduce the paper's figures on the built-in default world");
  cmd->add_option("--scale", options->scale,
                  "World: tiny (CI), default (the paper world, ~5 min on 2 cores), full (2.5 km at 2 m), heldout, heldout2, heldout3 (default size, other seeds)");
  cmd->add_option("-o,--output", options->output, "Output folder (default out/paper)");
  cmd->add_option("--preset", options->presets,
                  "Run only these presets (compare, grid-similar, grid-different, camera-speed, "
                  "depth-quality, depth-noise, appearance-change)");
  cmd->add_option("--threads", options->threads, "Worker threads (0 = all cores)");
  cmd->add_option("--scenes", options->scenes_dir, "Folder of the world YAMLs (default scenes)");
  cmd->add_option("--features", options->features,
                  "learned (the committed model trained in simulation, its global head for top-N; "
                  "default) or builtin (weight-free filter bank, VLAD top-N)")
      ->check(CLI::IsMember({"learned", "builtin"}));
  cmd->add_option("--model", options->model, "Learned model YAML (default models/janus-features-v14.yaml)");
  cmd->add_option("--top-n", options->top_n, "Candidates seq2single and LoST-X re-rank, every preset (default 20)")
      ->check(CLI::Range(1, 10000));
  auto anchor = std::make_shared<SequenceAnchor>(SequenceAnchor::kStart);
  AddSequenceAnchorOption(cmd, anchor.get())->description(
      "Where each candidate sits in its reference sequence, every preset: start (default here: "
      "the queries look toward the reference's later frames), centre or end");
  auto global_weight = std::make_shared<double>(0);
  cmd->add_option("--global-weight", *global_weight,
                  "seq2single's global term g, every preset (default 2 with learned features, 0 with "
                  "builtin ones; 0 is the paper's score)");
  cmd->callback([options, anchor, global_weight, cmd] {
    if (cmd->count("--sequence-anchor")) options->sequence_anchor = *anchor;
    if (cmd->count("--global-weight")) options->global_weight = *global_weight;
    CheckOutputFolder(options->output, "janus paper --output", "output folder", /*from_file=*/false);
    // The shipped world YAMLs when run from outside the repository.
    if (options->scenes_dir == "scenes" && !std::filesystem::exists("scenes/default.yaml"))
      options->scenes_dir = std::filesystem::path(JANUS_SOURCE_DIR) / "scenes";
    const auto summary = experiments::RunPaper(*options);
    std::printf("paper: report %s\n", summary.index.string().c_str());
    for (const auto& [stage, s] : summary.seconds) std::printf("  %-24s %8.1f s\n", stage.c_str(), s);
  });
}

}  // namespace janus::apps
