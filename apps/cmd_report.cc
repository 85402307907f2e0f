// janus report: (re)write the figures and HTML report of a sweep from its results.
//
//   janus report SWEEP.yaml [-o OUTPUT]
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "core/error.h"
#include "core/safe_path.h"
#include "experiments/figures.h"
#include "experiments/results_db.h"
#include "experiments/sweep_spec.h"
#include "experiments/world_sweep.h"

namespace janus::apps {

void RegisterReport(CLI::App* app) {
  auto spec_path = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  CLI::App* cmd = app->add_subcommand("report", "Write the HTML report of a sweep");
  cmd->add_option("spec", *spec_path, "Sweep YAML whose results to report")->required();
  cmd->add_option("-o,--output", *output, "The sweep's output folder (overrides the YAML's)");
  cmd->callback([spec_path, output] {
    experiments::SweepSpec spec = experiments::LoadSweepSpec(*spec_path);
    if (!output->empty()) {
      CheckOutputFolder(*output, "janus report --output", "output folder", /*from_file=*/false);
      spec.output = *output;
    }
    if (spec.world.empty()) {
      const auto rows = experiments::ReadResultsDb(spec.output / "results.sqlite");
      const auto html = experiments::WriteSweepReport(spec, rows, {});
      std::printf("report %s\n", html.string().c_str());
      return;
    }
    // A sweep that generated its data: each world's report, then the one over the values.
    const auto variants = experiments::PlanWorldVariants(spec);
    for (const auto& v : variants) {
      const auto rows = experiments::ReadResultsDb(v.sweep.output / "results.sqlite");
      std::printf("report %s\n", experiments::WriteSweepReport(v.sweep, rows, {}).string().c_str());
    }
    if (!spec.world_key.empty()) {
      const auto html =
          experiments::WriteWorldSweepReport(spec, variants, experiments::CollectWorldRows(spec, variants));
      std::printf("report %s\n", html.string().c_str());
    }
  });
}

}  // namespace janus::apps
