#include "core/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "core/logging.h"

namespace janus {

Progress::Progress(std::string label, long total, double interval_s)
    : label_(std::move(label)), total_(total), interval_s_(interval_s) {
  start_ = last_print_ = std::chrono::steady_clock::now();
  tty_ = ::isatty(STDERR_FILENO);
  enabled_ = CurrentVerbosity() != Verbosity::kQuiet;
}

Progress::~Progress() { Finish(); }

std::string Progress::Format(const std::string& label, long done, long total, double elapsed) {
  char buf[256];
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double pct = total > 0 ? 100.0 * done / total : 100.0;
  std::string eta = "--";
  if (rate > 0 && total >= done) {
    const long s = std::lround((total - done) / rate);
    char e[32];
    std::snprintf(e, sizeof(e), "%ld:%02ld", s / 60, s % 60);
    eta = e;
  }
  std::snprintf(buf, sizeof(buf), "%s: %ld/%ld (%.0f%%) %.2f/s ETA %s elapsed %.1fs",
                label.c_str(), done, total, pct, rate, eta.c_str(), elapsed);
  return buf;
}

void Progress::Print(bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = Format(label_, done_.load(), total_, elapsed);
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::Tick(long n) {
  done_ += n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since >= (tty_ ? 0.2 : interval_s_)) {
    last_print_ = now;
    Print(false);
  }
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) Print(true);
}

}  // namespace janus
