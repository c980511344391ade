// Where a run's wall time goes (the stages' cost records, docs/benchmarks.md): a steady clock read
// around each phase of a step, outside the parallel regions. Timing only: no result depends on it.
#pragma once

#include <chrono>

namespace fragsim {

struct PhaseTimes {
  double neighbors_s = 0.0;    ///< neighbour-list checks and rebuilds
  double beams_s = 0.0;        ///< the beam law and (P5), per beam
  double contacts_s = 0.0;     ///< per sphere: its beams' loads summed, contacts, plate, fields
  double integration_s = 0.0;  ///< the integrator's passes
  double recording_s = 0.0;    ///< a scene's series, wave front, snapshots
  double checkpoints_s = 0.0;  ///< a stage's checkpoint writes
  long long neighbor_builds = 0;  ///< how many times the neighbour list was built (not a time)
};

/// lap() returns the seconds since construction or the previous lap.
class PhaseClock {
 public:
  PhaseClock() : last_(std::chrono::steady_clock::now()) {}
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_;
};

}  // namespace fragsim
