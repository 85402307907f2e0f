#include "core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace janus {
namespace {
Verbosity g_verbosity = Verbosity::kNormal;
}

void InitLogging(Verbosity verbosity) {
  g_verbosity = verbosity;
  auto logger = spdlog::stderr_color_mt("janus");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^[%L]%$ %v");
  switch (verbosity) {
    case Verbosity::kQuiet: spdlog::set_level(spdlog::level::warn); break;
    case Verbosity::kNormal: spdlog::set_level(spdlog::level::info); break;
    case Verbosity::kVerbose: spdlog::set_level(spdlog::level::debug); break;
  }
}

Verbosity CurrentVerbosity() { return g_verbosity; }

}  // namespace janus
