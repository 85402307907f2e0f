// Progress of a long loop on stderr: "label: done/total (pct) rate/s ETA".
// On a TTY the line is redrawn in place; otherwise a line is printed at most every
// `interval_s` seconds and at the end. Silent when logging is quiet. Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace janus {

class Progress {
 public:
  Progress(std::string label, long total, double interval_s = 5.0);
  ~Progress();  // Finish() if not yet called.
  void Tick(long n = 1);
  void Finish();
  long done() const { return done_.load(); }

  // The text of one status line (also used by tests).
  static std::string Format(const std::string& label, long done, long total, double elapsed_s);

 private:
  void Print(bool final_line);

  std::string label_;
  long total_;
  double interval_s_;
  std::atomic<long> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  std::mutex mutex_;
  bool tty_ = false;
  bool enabled_ = true;
  bool finished_ = false;
};

}  // namespace janus
