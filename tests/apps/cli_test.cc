// The CLI's contract: every subcommand exists with --help, exit codes 0/1/2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace janus {
namespace {

using ::testing::HasSubstr;
using testing_util::RunJanus;

TEST(Cli, HelpListsEverySubcommand) {
  const auto r = RunJanus("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"generate", "render", "extract", "match", "evaluate", "sweep", "report",
                        "paper", "import", "export", "bench"})
    EXPECT_THAT(r.out, HasSubstr(c)) << c;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* c : {"generate", "render", "extract", "match", "evaluate", "sweep", "report",
                        "paper", "import", "export", "bench"}) {
    const auto r = RunJanus(std::string(c) + " --help");
    EXPECT_EQ(r.exit_code, 0) << c << ": " << r.err;
    EXPECT_THAT(r.out, HasSubstr(c));
  }
}

TEST(Cli, VersionPrintsVersionAndCommit) {
  const auto r = RunJanus("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, ::testing::MatchesRegex("janus [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit [0-9a-f]+(\\+dirty)?\\)\n"));
}

TEST(Cli, UnknownSubcommandOrOptionIsBadInput) {
  EXPECT_EQ(RunJanus("frobnicate").exit_code, 2);
  EXPECT_EQ(RunJanus("--no-such-flag").exit_code, 2);
}

}  // namespace
}  // namespace janus
