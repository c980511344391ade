// Small helpers shared by the validation tests (tests/validation/): the study's beam law and force
// model (SPEC §1.2, §3) and the angular momentum of a particle store. Values: study_constants.hpp.
#pragma once

#include <complex>
#include <cstddef>

#include <Eigen/Eigenvalues>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/vec.hpp"
#include "support/study_constants.hpp"

namespace fragsim::test {

/// The study's beam (E_b, G_b, d of SPEC §3) with the given bending variant (BeamLaw's default
/// when none is given).
inline BeamLaw study_beam() { return BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}}; }
inline BeamLaw study_beam(BendingVariant v) {
  return BeamLaw{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}, v};
}

/// A force model of the study's beams only (no contacts), breaking (P5) on or off.
inline ForceModel study_beam_model(bool breaking) {
  ForceModel m;
  m.beams = study_beam();
  m.breaking = breaking;
  return m;
}

/// Angular momentum about the origin: orbital plus spin (isotropic spheres, L_spin = I w).
inline Vec3 angular_momentum(const ParticleStore& p) {
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    l += p.mass_kg[i] * p.position_m[i].cross(p.velocity_m_s[i]) + p.inertia_kg_m2[i] * p.angular_velocity_rad_s[i];
  return l;
}

/// The principal root of a one-step matrix of the scalar recursion on x'' = -x at step z: its
/// eigenvalue closest to the exact e^{iz}.
template <class Matrix>
std::complex<double> principal_root_of(const Matrix& step, double z) {
  const Eigen::EigenSolver<Matrix> es(step, false);
  std::complex<double> best = es.eigenvalues()(0);
  for (int k = 1; k < step.rows(); ++k)
    if (std::abs(es.eigenvalues()(k) - std::polar(1.0, z)) < std::abs(best - std::polar(1.0, z)))
      best = es.eigenvalues()(k);
  return best;
}

}  // namespace fragsim::test
