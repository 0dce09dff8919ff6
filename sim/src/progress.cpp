#include "granular_sim/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace granular {

namespace {
std::string duration(double s) {
  if (s < 0 || s > 1e7) return "?";
  const auto t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}
}  // namespace

Progress::Progress(std::string label, std::int64_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(std::int64_t done) {
  if (quiet_) return;
  if (start_done_ < 0) start_done_ = done;  // a resumed phase starts part-way
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.5 : 30.0)) return;
  last_ = now;
  print(done, false);
}

void Progress::finish() {
  if (quiet_) return;
  print(total_, true);
}

void Progress::print(std::int64_t done, bool final_line) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const double made = static_cast<double>(done - std::max<std::int64_t>(start_done_, 0));
  const double eta = made > 0 ? elapsed * static_cast<double>(total_ - done) / made : -1.0;
  if (tty_) {
    const int width = 30, filled = static_cast<int>(frac * width);
    fmt::print(stderr, "\r{:<9} [{}{}] {:5.1f}%  elapsed {}  ETA {}   ", label_, std::string(filled, '#'),
               std::string(width - filled, '.'), 100.0 * frac, duration(elapsed), duration(eta));
    if (final_line) fmt::print(stderr, "\n");
  } else {
    fmt::print(stderr, "{}: {:5.1f}% ({} of {} steps), elapsed {}, ETA {}\n", label_, 100.0 * frac, done, total_,
               duration(elapsed), final_line ? "0s" : duration(eta));
  }
  std::fflush(stderr);
}

}  // namespace granular
