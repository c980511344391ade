#include "fragsim/util/progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace fragsim {

Progress::Progress(std::string label, std::int64_t total, double interval_s)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      interval_s_(interval_s),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(std::int64_t done, const std::string& extra) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.25 : interval_s_)) return;
  last_ = now;
  print(done, extra, false);
}

void Progress::finish(const std::string& extra) { print(total_, extra, true); }

void Progress::print(std::int64_t done, const std::string& extra, bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const double percent = 100.0 * static_cast<double>(done) / static_cast<double>(total_);
  std::fprintf(stderr, "%s%s: %5.1f%%  %lld/%lld  %.3g steps/s  elapsed %.1f s  ETA %.1f s%s%s%s",
               tty_ ? "\r" : "", label_.c_str(), percent, static_cast<long long>(done),
               static_cast<long long>(total_), rate, elapsed, final ? 0.0 : eta,
               extra.empty() ? "" : "  ", extra.c_str(), (tty_ && !final) ? "\033[K" : "\n");
  std::fflush(stderr);
}

}  // namespace fragsim
