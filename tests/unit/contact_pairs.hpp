// Shared by the contact-law tests (test_contact.cpp, test_contact_viscous.cpp): the study's
// values, the laws of both damping readings, random sphere pairs in contact and k_H written out
// independently (SPEC §1.1, (P1)).
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "fragsim/engine/contact.hpp"
#include "fragsim/engine/vec.hpp"
#include "support/study_constants.hpp"

namespace contact_test {

using namespace fragsim;

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
// Study values (SPEC §3, support/study_constants.hpp): E_p = 3 GPa, D1 = 0.5 mm, D2 = 0.95 D1,
// rho = 3000, E_w = 70 GPa, mu = 1, gamma_n = 0.25, gamma_t = 0.05. Poisson ratios are not in the
// table: nu_p = 0.2 (params/particles.toml) and, a choice of these tests, nu_w = 0.3.
inline constexpr double kEp = fragsim::test::kParticleHertzModulus_Pa, kNup = fragsim::test::kParticlePoisson;
inline constexpr double kEw = fragsim::test::kPlateModulus_Pa, kNuw = 0.3;
inline constexpr double kR1 = fragsim::test::kR1_m, kR2 = fragsim::test::kDiameterRatio * fragsim::test::kR1_m;
inline constexpr double kRho = fragsim::test::kDensity_kg_m3;

inline double mass_of(double R) { return kRho * 4.0 / 3.0 * std::numbers::pi * R * R * R; }

inline HertzContactLaw sphere_law(double gn = 0.0, double gt = 0.0, double mu = 0.0) {
  return HertzContactLaw{kEp / (1.0 - kNup * kNup), gn, gt, mu};  // (P1): E_p / (1 - nu_p^2)
}

/// The study's printed reading (SPEC §1.1): gamma in 1/s, damping force gamma m_eff v.
inline HertzContactLaw viscous_law(double gn, double gt = 0.0, double mu = 0.0) {
  return HertzContactLaw{kEp / (1.0 - kNup * kNup), gn, gt, mu, DampingLaw::viscous};
}

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

/// A random sphere pair in contact: the caller keeps the vectors alive (ContactBody holds refs).
struct PairState {
  Vec3 xi, xj, vi, vj, wi, wj, n;
  double Ri, Rj, mi, mj, overlap;
};

inline PairState random_pair(std::mt19937_64& rng, double v_scale, double w_scale) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  PairState s;
  s.Ri = u(rng) < 0.5 ? kR1 : kR2;
  s.Rj = u(rng) < 0.5 ? kR1 : kR2;
  s.mi = mass_of(s.Ri);
  s.mj = mass_of(s.Rj);
  s.xi = 1e-3 * Vec3(g(rng), g(rng), g(rng));
  s.overlap = 0.02 * kR1 * u(rng) + 1e-9;
  const Vec3 dir = random_unit(rng);
  s.xj = s.xi + (s.Ri + s.Rj - s.overlap) * dir;
  const Vec3 r = s.xj - s.xi;
  s.n = r / r.norm();
  s.overlap = s.Ri + s.Rj - r.norm();  // consistent with the rounded positions, as ForceField does
  s.vi = v_scale * Vec3(g(rng), g(rng), g(rng));
  s.vj = v_scale * Vec3(g(rng), g(rng), g(rng));
  s.wi = w_scale * Vec3(g(rng), g(rng), g(rng));
  s.wj = w_scale * Vec3(g(rng), g(rng), g(rng));
  return s;
}

/// The pairs of the friction tests: every third one slow (v ~ 0.05 m/s, w ~ 10 rad/s), the others
/// fast (v ~ 5 m/s, w ~ 2e4 rad/s).
inline PairState random_friction_pair(std::mt19937_64& rng, int trial) {
  return random_pair(rng, trial % 3 == 0 ? 0.05 : 5.0, trial % 3 == 0 ? 10.0 : 2e4);
}

/// i's sliding velocity w.r.t. j at the contact point, from independent contact-point kinematics
/// (lever arms R - overlap/2 along n).
inline Vec3 contact_slide(const PairState& s) {
  const double arm_i = s.Ri - 0.5 * s.overlap, arm_j = s.Rj - 0.5 * s.overlap;
  const Vec3 vci = s.vi + s.wi.cross(arm_i * s.n);
  const Vec3 vcj = s.vj + s.wj.cross(-arm_j * s.n);
  return vci - vcj;
}

inline ContactLoad eval_ij(const HertzContactLaw& law, const PairState& s) {
  const ContactBody i{s.xi, s.vi, s.wi, s.Ri, s.mi};
  const ContactBody j{s.xj, s.vj, s.wj, s.Rj, s.mj};
  return sphere_contact(law, i, j, s.n, s.overlap);
}
inline ContactLoad eval_ji(const HertzContactLaw& law, const PairState& s) {
  const ContactBody i{s.xi, s.vi, s.wi, s.Ri, s.mi};
  const ContactBody j{s.xj, s.vj, s.wj, s.Rj, s.mj};
  const Vec3 minus_n = -s.n;
  return sphere_contact(law, j, i, minus_n, s.overlap);
}

/// k_H = (4/3) E* sqrt(R_eff), written out here independently of HertzContactLaw (P1).
inline double k_hertz(double E_star, double Ri, double Rj) {
  const double R_eff = Ri * Rj / (Ri + Rj);
  return 4.0 / 3.0 * E_star * std::sqrt(R_eff);
}


}  // namespace contact_test
