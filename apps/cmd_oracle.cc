// janus oracle-bound: what perfect features would give seq2single on a dataset
// (experiments/oracle_bound.h, docs/learning.md).
#include <iostream>

#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/dataset.h"
#include "core/error.h"
#include "experiments/oracle_bound.h"

namespace janus::apps {
namespace {

TraverseCamera ParseTraverseCamera(const std::string& s, const char* option) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == s.size() ||
      s.find('/', slash + 1) != std::string::npos)
    JANUS_INPUT_ERROR("janus oracle-bound " << option << " '" << s
                      << "': expected TRAVERSE/CAMERA, e.g. reference/rear");
  return {s.substr(0, slash), s.substr(slash + 1)};
}

}  // namespace

void RegisterOracleBound(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "oracle-bound",
      "Upper bounds of seq2single from GT geometry: the model's tensor, its keypoints with "
      "perfect descriptors, and a perfectly invariant dense feature");
  struct Args {
    std::string dataset, reference, out;
    std::vector<std::string> queries;
    OracleBoundOptions options;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("dataset", a->dataset, "Dataset folder (needs GT depth, poses, calibration)")->required();
  cmd->add_option("--reference", a->reference, "Reference TRAVERSE/CAMERA, e.g. reference/rear")->required();
  cmd->add_option("--query", a->queries, "Query TRAVERSE/CAMERA (repeatable), e.g. query_summer/front")->required();
  cmd->add_option("-o,--output", a->out, "Output folder (cells.csv, queries.csv)")->required();
  cmd->add_option("--model", a->options.model, "Learned feature model YAML (default models/janus-features-v14.yaml)");
  cmd->add_option("--sigma", a->options.sigma_m, "Bandwidth of the oracle code, metres (default 2)");
  cmd->add_option("--top-n", a->options.top_n, "Candidates from the model's global head (default 5)");
  cmd->add_option("--radius", a->options.radius_m, "Recall radius, metres (default 30)");
  cmd->add_option("--max-depth", a->options.max_depth_m, "Cells beyond this have no oracle code, metres (default 80)");
  cmd->add_option("--seed", a->options.seed, "Seed of the oracle code (default 1)");
  cmd->add_option("--threads", a->options.threads, "Worker threads (0 = all cores)");
  AddSequenceAnchorOption(cmd, &a->options.sequence_anchor);
  cmd->callback([a] {
    CheckOutputFolder(a->out, "janus oracle-bound --output", "output folder", /*from_file=*/false);
    const TraverseCamera ref = ParseTraverseCamera(a->reference, "--reference");
    std::vector<TraverseCamera> queries;
    for (const auto& q : a->queries) queries.push_back(ParseTraverseCamera(q, "--query"));
    const Dataset dataset = Dataset::Open(a->dataset);
    const OracleBoundResult result = RunOracleBound(dataset, ref, queries, a->options);
    WriteOracleBound(a->out, result, a->options);
    std::cout << OracleBoundSummary(result, a->options) << "wrote " << a->out
              << "/cells.csv and queries.csv\n";
  });
}

}  // namespace janus::apps
