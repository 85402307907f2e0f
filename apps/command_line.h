// The command line janus was started with, as a shell would re-run it: recorded verbatim in
// trained models (`training: command`), so a model names exactly the command that made it.
#pragma once

#include <string>

namespace janus::apps {

// `arg` quoted for a POSIX shell when it holds anything beyond [A-Za-z0-9_-+=./:,@%].
std::string ShellQuote(const std::string& arg);
// Called once by main: "janus" followed by argv[1..], each ShellQuote'd.
void SetInvokedCommandLine(int argc, const char* const* argv);
// What SetInvokedCommandLine stored ("" before).
const std::string& InvokedCommandLine();

}  // namespace janus::apps
