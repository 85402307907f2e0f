// janus: the command-line entry point. One table of subcommands; nothing else.
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/command_line.h"
#include "apps/commands.h"
#include "core/allocator.h"
#include "core/version.h"
#include "core/error.h"
#include "core/logging.h"
#include "matcher/baselines/baselines.h"

int main(int argc, char** argv) {
  using namespace janus;
  // Over a file-size limit (ulimit -f) a write fails with EFBIG, which janus reports as a
  // failed write (exit 1, the temporary removed), instead of SIGXFSZ killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  KeepFreedMemoryForReuse();  // Large tensors reuse the heap's pages (core/allocator.h).
  apps::SetInvokedCommandLine(argc, argv);
  CLI::App app{"janus: visual place recognition from opposing viewpoints under appearance "
               "change (simulation, sequence-to-single matching, characterisation)"};
  app.require_subcommand(0, 1);
  bool verbose = false, quiet = false, version = false;
  app.add_flag("-v,--verbose", verbose, "Debug logging on stderr");
  app.add_flag("-q,--quiet", quiet, "Warnings and errors only; no progress lines");
  app.add_flag("--version", version, "Print the version and git commit");
  app.parse_complete_callback([&] {
    InitLogging(quiet ? Verbosity::kQuiet : verbose ? Verbosity::kVerbose : Verbosity::kNormal);
  });

  RegisterBaselinePlaceMatchers();  // vlad_top1 (alias netvlad_top1), lostx, lostx_no_layout, seq2single+layout
  apps::RegisterGenerate(&app);
  apps::RegisterRender(&app);
  apps::RegisterExtract(&app);
  apps::RegisterMatch(&app);
  apps::RegisterEvaluate(&app);
  apps::RegisterEvaluateDepth(&app);
  apps::RegisterSweep(&app);
  apps::RegisterReport(&app);
  apps::RegisterPaper(&app);
  apps::RegisterImport(&app);
  apps::RegisterExport(&app);
  apps::RegisterBench(&app);
  apps::RegisterTrain(&app);
  apps::RegisterOracleBound(&app);

  try {
    app.parse(argc, argv);
    if (version) {
      std::printf("janus %s (commit %s)\n", kVersion, kGitCommit);
      return 0;
    }
    if (app.get_subcommands().empty()) {
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "janus: %s (see --help)\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "janus: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "janus: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
