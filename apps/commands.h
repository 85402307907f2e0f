// The janus CLI: one registration function per subcommand, each in its own cmd_*.cc.
// A subcommand's callback throws InputError for bad input (exit 2) and any other
// exception for failures (exit 1).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace janus::apps {

void RegisterGenerate(CLI::App* app);
void RegisterRender(CLI::App* app);
void RegisterExtract(CLI::App* app);
void RegisterMatch(CLI::App* app);
void RegisterEvaluate(CLI::App* app);
void RegisterEvaluateDepth(CLI::App* app);  // apps/cmd_evaluate_depth.cc
void RegisterSweep(CLI::App* app);
void RegisterReport(CLI::App* app);
void RegisterPaper(CLI::App* app);
void RegisterImport(CLI::App* app);
void RegisterExport(CLI::App* app);
void RegisterBench(CLI::App* app);
void RegisterTrain(CLI::App* app);  // apps/cmd_train.cc
void RegisterOracleBound(CLI::App* app);  // apps/cmd_oracle.cc
// `janus bench <what>` targets, registered on the bench subcommand.
void RegisterBenchRender(CLI::App* bench);
void RegisterBenchMatch(CLI::App* bench);
void RegisterBenchSweep(CLI::App* bench);
void RegisterBenchFeatures(CLI::App* bench);  // apps/bench_features.cc
void RegisterBenchDepth(CLI::App* bench);     // apps/bench_depth.cc

}  // namespace janus::apps
