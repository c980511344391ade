// Progress of a long loop on stderr: percent, rate, ETA. On a terminal one line redrawn in
// place; otherwise plain lines at most every `interval_s` seconds (logs, make, CI).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace fragsim {

class Progress {
 public:
  Progress(std::string label, std::int64_t total, double interval_s = 5.0);
  /// Reports `done` of `total`; `extra` is appended (e.g. "broken 123").
  void update(std::int64_t done, const std::string& extra = {});
  void finish(const std::string& extra = {});

 private:
  void print(std::int64_t done, const std::string& extra, bool final);
  std::string label_;
  std::int64_t total_;
  double interval_s_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace fragsim
