// janus evaluate: Evaluate matches against ground truth (recall@radius, recall@N, PR/AUC).
#include "apps/commands.h"

namespace janus::apps {

void RegisterEvaluate(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("evaluate", "Evaluate matches against ground truth (recall@radius, recall@N, PR/AUC)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("evaluate", "recall and PR evaluation (issue 4)"); });
}

}  // namespace janus::apps
