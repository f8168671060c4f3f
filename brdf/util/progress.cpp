// Progress bar implementation (see progress.h).
#include "brdf/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace facet {

namespace {
std::atomic<bool> g_progress_enabled{true};

std::string format_duration(double s) {
  char buf[32];
  if (!(s >= 0) || s > 1e7) return "--";
  int t = static_cast<int>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%dh%02dm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%dm%02ds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

std::string format_rate(double r) {
  char buf[32];
  if (r >= 1e9) std::snprintf(buf, sizeof buf, "%.2fG", r / 1e9);
  else if (r >= 1e6) std::snprintf(buf, sizeof buf, "%.2fM", r / 1e6);
  else if (r >= 1e3) std::snprintf(buf, sizeof buf, "%.2fk", r / 1e3);
  else std::snprintf(buf, sizeof buf, "%.2f", r);
  return buf;
}
}  // namespace

void set_progress_enabled(bool enabled) { g_progress_enabled = enabled; }
bool progress_enabled() { return g_progress_enabled; }

Progress::Progress(std::string label, uint64_t total, std::string unit, bool enabled)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total ? total : 1),
      enabled_(enabled && g_progress_enabled), tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { done(); }

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::add(uint64_t n) {
  count_ += n;
  if (!enabled_ || !tty_) return;
  int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::steady_clock::now() - start_).count();
  int64_t last = last_draw_ns_.load();
  if (now - last < 100'000'000) return;
  if (!last_draw_ns_.compare_exchange_strong(last, now)) return;
  draw(false);
}

void Progress::done() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  if (count_ > total_) count_ = total_;
  draw(true);
}

void Progress::draw(bool final_line) {
  uint64_t c = std::min<uint64_t>(count_.load(), total_);
  double frac = double(c) / double(total_);
  double t = elapsed_seconds();
  double rate = t > 0 ? c / t : 0;
  double left = (rate > 0 && c < total_) ? (total_ - c) / rate : 0;
  const int width = 30;
  int filled = static_cast<int>(frac * width);
  std::string bar(filled, '=');
  if (filled < width) bar += '>' + std::string(width - filled - 1, ' ');
  char line[256];
  std::snprintf(line, sizeof line, "%-18s [%s] %5.1f%%  %s %s/s  %s elapsed  %s left",
                label_.c_str(), bar.c_str(), 100 * frac, format_rate(rate).c_str(),
                unit_.c_str(), format_duration(t).c_str(),
                final_line ? "0s" : format_duration(left).c_str());
  if (tty_)
    std::fprintf(stderr, "\r%s%s", line, final_line ? "\n" : "");
  else if (final_line)
    std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
}

}  // namespace facet
