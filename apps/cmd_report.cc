// janus report: Write the HTML report of a sweep.
#include "apps/commands.h"

namespace janus::apps {

void RegisterReport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("report", "Write the HTML report of a sweep");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("report", "HTML reports (issue 6)"); });
}

}  // namespace janus::apps
