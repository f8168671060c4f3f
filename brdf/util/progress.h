// A thread-safe progress bar for long loops (fits, renders, acquisitions), written to stderr:
// label, bar, percentage, rate, elapsed and remaining time. Quiet when stderr is not a
// terminal unless forced, so logs and CI output stay readable (one final line is printed).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace facet {

class Progress {
 public:
  /// total: number of work units; unit: what a unit is called in the rate ("samples").
  Progress(std::string label, uint64_t total, std::string unit = "items", bool enabled = true);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Add finished units (thread-safe, cheap; redraws at most ~10 times a second).
  void add(uint64_t n = 1);
  /// Print the final line (called by the destructor if not called before).
  void done();
  double elapsed_seconds() const;

 private:
  void draw(bool final_line);
  std::string label_, unit_;
  uint64_t total_;
  bool enabled_, tty_, finished_ = false;
  std::atomic<uint64_t> count_{0};
  std::chrono::steady_clock::time_point start_;
  std::atomic<int64_t> last_draw_ns_{0};
  std::mutex mutex_;
};

/// Process-wide switch (e.g. --quiet): when false, no progress bar draws.
void set_progress_enabled(bool enabled);
bool progress_enabled();

}  // namespace facet
