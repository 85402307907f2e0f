// Logging on stderr through spdlog.
#pragma once

#include <spdlog/spdlog.h>

namespace janus {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Sets up the default spdlog logger on stderr: quiet = warnings and errors only,
// normal = info, verbose = debug.
void InitLogging(Verbosity verbosity);
Verbosity CurrentVerbosity();

}  // namespace janus

#define JANUS_LOG_INFO(...) ::spdlog::info(__VA_ARGS__)
#define JANUS_LOG_DEBUG(...) ::spdlog::debug(__VA_ARGS__)
#define JANUS_LOG_WARN(...) ::spdlog::warn(__VA_ARGS__)
#define JANUS_LOG_ERROR(...) ::spdlog::error(__VA_ARGS__)
