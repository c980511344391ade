#include "fragsim/engine/weibull.hpp"

namespace fragsim {

void draw_thresholds(BeamStore& beams, const WeibullDistribution& strain,
                     const WeibullDistribution& rotation_rad, std::uint64_t seed) {
  Rng rng(seed);
  for (std::size_t k = 0; k < beams.size(); ++k) {
    beams.strain_threshold[k] = strain.sample(rng);
    beams.rotation_threshold_rad[k] = rotation_rad.sample(rng);
  }
}

}  // namespace fragsim
