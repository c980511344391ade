// The printed (P3) beam law in motion (SPEC §1.2; beams.hpp BendingVariant::printed): two free
// spheres joined by one beam, bent and spun at t = 0, integrated by velocity Verlet without
// breaking, contacts, plate or drag. The printed law derives from no energy: its forces are
// -dU/dx of the frame element's U plus a non-conservative part F_nc (minus half the bending
// shear), its torques are exactly -dU/drotation.
//
// (a) Energy. Verlet's kick–drift–kick gives, per step and exactly (translations; rotations alike
//     with tau, I and the rotation vector dt w_{k+1/2} of the quaternion update),
//       K_{k+1} - K_k = (F_k + F_{k+1})/2 . dx_k + (dt^2/8) (|F_{k+1}|^2 - |F_k|^2)/m,
//     dx_k = dt v_{k+1/2}; for a quadratic U the trapezoid -(F^c_k + F^c_{k+1})/2 . dx_k is exactly
//     U_{k+1} - U_k. So with the work of F_nc counted as Verlet moves the spheres,
//       W_{k+1} - W_k = (F^nc_k + F^nc_{k+1})/2 . dx_k,
//     K + U - W = E(0) + (dt^2/8) (Phi_k - Phi_0),  Phi = sum |F|^2/m + |tau|^2/I,
//     to the beam's geometric nonlinearity (U is quadratic only to first order in the rotations):
//     a closure error of O(dt^2), bounded, that falls 4x when dt halves. The engine integrates
//     the power P = F_nc . v with the trapezoid rule (Simulation::beam_nonconservative_work_J); the
//     test checks that quantity against this budget, and computes the consistent W above from the
//     law itself alongside.
// (b) Angular momentum. For Verlet L_{k+1} - L_k = (dt/2)(N_k + N_{k+1}) exactly, N the system's
//     net torque sum x x F + tau at the step's positions (the drift adds v x v = 0). The printed
//     beam's net torque is tau_i + tau_j + (x_j - x_i) x F_j = (x_j - x_i) x F_nc =
//     -(EI/2L0)[cos th_i (4 b_i + 2 b_j) + cos th_j (4 b_j + 2 b_i)] = -3 EI (b_i + b_j)/L0 to
//     first order (b_k = n x a_k, |b_k| = sin th_k). Euler–Bernoulli: N = 0 to rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/integrators.hpp"
#include "fragsim/engine/simulation.hpp"
#include "support/study_constants.hpp"
#include "support/study_models.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The study's beam and spheres (SPEC §3): support/study_constants.hpp.
constexpr double kDuration = 40e-6;  // ~45 periods of the slowest bending mode (~0.9 us)

BeamLaw law_of(BendingVariant v) { return study_beam(v); }

ForceModel model_of(BendingVariant v) {
  ForceModel m;
  m.beams = law_of(v);
  m.breaking = false;
  return m;
}

/// Two spheres on the x axis, centre of mass at the origin, one beam at rest; then end i bent by
/// 2e-3 rad about z and 0.5e-3 about y, end j by 1e-3 about z, -1e-3 about y and twisted by
/// 0.5e-3; opposite transverse velocities and spins of the size a 1e-3 rad oscillation at
/// omega ~ 7e6 rad/s has (kinetic ~ elastic energy). Zero total momentum; nonzero L.
struct TwoSpheres {
  ParticleStore p;
  BeamStore b;
};
TwoSpheres bent_pair() {
  TwoSpheres s;
  s.p.add_sphere(Vec3(-0.5 * kBeamLength_m, 0, 0), kR1_m, kDensity_kg_m3);
  s.p.add_sphere(Vec3(0.5 * kBeamLength_m, 0, 0), kR1_m, kDensity_kg_m3);
  s.b.add_beam_at_rest(s.p, 0, 1, 1.0, 1.0);
  s.p.orientation[0] = quat_from_rotation_vector(Vec3(0.0, 0.5e-3, 2e-3)) * s.p.orientation[0];
  s.p.orientation[1] = quat_from_rotation_vector(Vec3(0.5e-3, -1e-3, 1e-3)) * s.p.orientation[1];
  const Vec3 v(0.3, 1.5, -0.8);  // m/s
  s.p.velocity_m_s[0] = v;
  s.p.velocity_m_s[1] = -v;
  s.p.angular_velocity_rad_s[0] = Vec3(2e3, -4e3, 6e3);
  s.p.angular_velocity_rad_s[1] = Vec3(-1e3, 3e3, 5e3);
  return s;
}

double angular_momentum_scale(const ParticleStore& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    s += p.mass_kg[i] * p.position_m[i].norm() * p.velocity_m_s[i].norm() +
         p.inertia_kg_m2[i] * p.angular_velocity_rad_s[i].norm();
  return s;
}
/// The beam evaluated at the current state, with its net torque (exact and first-order form).
struct BeamNow {
  BeamLaw::Result r;
  Vec3 net_torque;     ///< tau_i + tau_j + (x_j - x_i) x F_j
  Vec3 first_order;    ///< -3 EI (b_i + b_j) / L0
  double first_order_error_bound;  ///< (EI/4L0)(th_i^2 |4b_i+2b_j| + th_j^2 |4b_j+2b_i|) >= |closed - first order|
};
BeamNow beam_now(const BeamLaw& law, const ParticleStore& p, const BeamStore& b) {
  BeamNow out;
  const Quat fi = end_frame(p.orientation[0], b.rest_frame_i[0]);
  const Quat fj = end_frame(p.orientation[1], b.rest_frame_j[0]);
  const Vec3 xi = p.position_m[0], xj = p.position_m[1];
  out.r = law.evaluate(xi, xj, fi, fj, b.rest_length_m[0]);
  out.net_torque = out.r.load.torque_on_i_N_m + out.r.load.torque_on_j_N_m + (xj - xi).cross(out.r.load.force_on_j_N);
  const Vec3 n = (xj - xi).normalized();
  const Vec3 bi = n.cross(rotated_x_axis(fi)), bj = n.cross(rotated_x_axis(fj));
  const double k_b = law.youngs_modulus_Pa * law.section.second_moment_m4() / b.rest_length_m[0];
  const double th_i = out.r.deformation.angle_i_rad, th_j = out.r.deformation.angle_j_rad;
  if (law.conservative()) {  // the frame element (study_literal alike): N = 0
    out.first_order = Vec3::Zero();
    out.first_order_error_bound = 0.0;
  } else {
    out.first_order = -3.0 * k_b * (bi + bj);
    out.first_order_error_bound =
        0.25 * k_b * (th_i * th_i * (4.0 * bi + 2.0 * bj).norm() + th_j * th_j * (4.0 * bj + 2.0 * bi).norm());
  }
  return out;
}

struct PairRun {
  BendingVariant variant{};
  double dt = 0.0;
  long steps = 0;
  double omega_max = 0.0;           ///< the engine's frequency bound (rad/s)
  double theta_max = 0.0;           ///< largest end angle over the run (rad)
  double e0 = 0.0, u_max = 0.0;
  double w_max = 0.0;               ///< max |W| (consistent tally)
  double w_engine_max = 0.0;        ///< max |Simulation::beam_nonconservative_work_J()|
  double closure = 0.0;             ///< max |K + U - W - E0|, consistent W
  double closure_engine = 0.0;      ///< max |K + U - W_engine - E0|
  double leading = 0.0;             ///< max (dt^2/8)|Phi - Phi_0|
  double residual = 0.0;            ///< max |K + U - W - E0 - (dt^2/8)(Phi - Phi_0)|
  double engine_minus_consistent = 0.0;  ///< W_engine - W at the end
  double predicted_bias = 0.0;      ///< -(dt^2/2) sum_k sum_i F^nc_i,k . F_i,k / m_i
  double l_scale = 0.0;             ///< sum m |x| |v| + I |w| at t = 0
  double l_change = 0.0;            ///< max |L - L0|
  double l_vs_torque = 0.0;         ///< max |L - L0 - int N dt| (law's N, trapezoid)
  double first_order_gap = 0.0;     ///< max |int N - int (-3EI(b_i+b_j)/L0)|
  double first_order_budget = 0.0;  ///< int of BeamNow::first_order_error_bound
  double net_torque_max = 0.0;
};

PairRun run_pair(BendingVariant variant, double dt) {
  const TwoSpheres s = bent_pair();
  const BeamLaw law = law_of(variant);
  SimulationConfig cfg;
  cfg.integrator = IntegratorKind::velocity_verlet;
  cfg.dt_s = dt;
  Simulation sim(s.p, s.b, model_of(variant), cfg);
  PairRun out;
  out.variant = variant;
  out.dt = dt;
  out.steps = std::lround(kDuration / dt);
  out.omega_max = sim.time_step().bound.omega_max_rad_s;
  const ParticleStore& p = sim.particles();
  // Loads of the initial state from the law (Simulation evaluates the same numbers, bitwise, in
  // its first step: tests/unit/test_beam_lanes).
  BeamNow now = beam_now(law, p, sim.beams());
  auto phi_of = [&](const BeamNow& bn) {  // Phi = sum |F|^2/m + |tau|^2/I
    const double f2 = bn.r.load.force_on_j_N.squaredNorm();
    return f2 / p.mass_kg[0] + f2 / p.mass_kg[1] + bn.r.load.torque_on_i_N_m.squaredNorm() / p.inertia_kg_m2[0] +
           bn.r.load.torque_on_j_N_m.squaredNorm() / p.inertia_kg_m2[1];
  };
  out.e0 = sim.kinetic_energy().total() + now.r.energy_J;
  const double phi0 = phi_of(now);
  const Vec3 l0 = angular_momentum(p);
  out.l_scale = angular_momentum_scale(p);
  double w = 0.0, first_budget = 0.0;
  Vec3 int_n = Vec3::Zero(), int_first = Vec3::Zero();
  for (long k = 0; k < out.steps; ++k) {
    const Vec3 x0_old = p.position_m[0], x1_old = p.position_m[1];
    const BeamNow before = now;
    sim.step();
    now = beam_now(law, p, sim.beams());
    // The store's loads are this beam's, bitwise (one beam; F_i = -F_j).
    EXPECT_TRUE(p.force_N[1] == now.r.load.force_on_j_N && p.torque_N_m[0] == now.r.load.torque_on_i_N_m);
    // Work of F_nc as Verlet moves the spheres: (F^nc_k + F^nc_{k+1})/2 . dx_k, both ends.
    const Vec3 fnc = 0.5 * (before.r.nonconservative_force_on_j_N + now.r.nonconservative_force_on_j_N);
    w += fnc.dot((p.position_m[1] - x1_old) - (p.position_m[0] - x0_old));
    // The engine's tally takes P_k = F^nc_k . v_{k-1/2} (the velocity the force field sees after
    // Verlet's drift) where dx_k needs v_{k+1/2} = v_{k-1/2} + dt F_k/m: per step it adds
    // -(dt^2/2) F^nc_k . F_k/m per sphere, and F^nc . F = -|F^nc|^2 (F^nc is minus the shear that
    // acts; the axial force is along n, F^nc across it), so the bias only grows.
    const Vec3 Fj = before.r.load.force_on_j_N, Fnc = before.r.nonconservative_force_on_j_N;
    out.predicted_bias -= 0.5 * dt * dt * Fnc.dot(Fj) * (1.0 / p.mass_kg[0] + 1.0 / p.mass_kg[1]);
    int_n += 0.5 * dt * (before.net_torque + now.net_torque);
    int_first += 0.5 * dt * (before.first_order + now.first_order);
    first_budget += 0.5 * dt * (before.first_order_error_bound + now.first_order_error_bound);

    const double e = sim.kinetic_energy().total() + now.r.energy_J;
    const double w_engine = sim.beam_nonconservative_work_J();
    const double lead = dt * dt / 8.0 * (phi_of(now) - phi0);
    out.theta_max = std::max({out.theta_max, now.r.deformation.angle_i_rad, now.r.deformation.angle_j_rad});
    out.u_max = std::max(out.u_max, now.r.energy_J);
    out.w_max = std::max(out.w_max, std::abs(w));
    out.w_engine_max = std::max(out.w_engine_max, std::abs(w_engine));
    out.closure = std::max(out.closure, std::abs(e - w - out.e0));
    out.closure_engine = std::max(out.closure_engine, std::abs(e - w_engine - out.e0));
    out.leading = std::max(out.leading, std::abs(lead));
    out.residual = std::max(out.residual, std::abs(e - w - out.e0 - lead));
    const Vec3 dl = angular_momentum(p) - l0;
    out.l_change = std::max(out.l_change, dl.norm());
    out.l_vs_torque = std::max(out.l_vs_torque, (dl - int_n).norm());
    out.first_order_gap = std::max(out.first_order_gap, (int_n - int_first).norm());
    out.first_order_budget = std::max(out.first_order_budget, first_budget);
    out.net_torque_max = std::max(out.net_torque_max, now.net_torque.norm());
  }
  out.engine_minus_consistent = sim.beam_nonconservative_work_J() - w;
  std::printf("[beam pair %s] dt = %.1e s (omega_max dt = %.4f), %ld steps, theta_max = %.2e rad: "
              "E0 = %.6e J, max U = %.6e J, max|W_nc| = %.4e J = %.3f max U; max|K+U-W-E0|/E0 = %.3e "
              "(leading (dt^2/8)|Phi-Phi0| %.3e, rest %.3e); engine tally: max|W| = %.4e J, "
              "max|K+U-W-E0|/E0 = %.3e, W_engine - W = %.5e J at the end (predicted %.5e J); "
              "max|L-L0| = %.4f of scale %.4e N m s, max|L-L0-int N dt| = %.2e N m s, max|N| = %.4e "
              "N m, max|int N - int(-3EI(b_i+b_j)/L0)| = %.3e (bound %.3e) N m s\n",
              bending_variant_name(variant), dt, out.omega_max * dt, out.steps, out.theta_max, out.e0,
              out.u_max, out.w_max, out.w_max / out.u_max, out.closure / out.e0, out.leading / out.e0,
              out.residual / out.e0, out.w_engine_max, out.closure_engine / out.e0,
              out.engine_minus_consistent, out.predicted_bias, out.l_change / out.l_scale, out.l_scale,
              out.l_vs_torque, out.net_torque_max, out.first_order_gap, out.first_order_budget);
  return out;
}

constexpr double kSteps[3] = {2e-9, 1e-9, 5e-10};

/// The runs, once per process (about 0.2 s each).
const std::vector<PairRun>& runs(BendingVariant v) {
  static std::vector<PairRun> printed, eb;
  std::vector<PairRun>& r = v == BendingVariant::printed ? printed : eb;
  if (r.empty())
    for (double dt : kSteps) r.push_back(run_pair(v, dt));
  return r;
}

/// Budget of (a), from the identity at the top: the leading term (dt^2/8)|Phi - Phi_0|, exact for a
/// quadratic U, plus the trapezoid remainders -(1/12) d^3U of the non-quadratic part of U along each
/// step. An estimate, not a bound: U's cubic part is O(theta) of its quadratic part near the
/// straight beam (b = n x a_k), its remainders carry (omega dt)^3 against the leading term's
/// (omega dt)^2 and alternate in sign, and what survives accumulates over the omega T radians of the
/// run (T its duration), giving rest ~ omega_max T theta_max^2 x leading; factor 3 on it. (Measured:
/// 0.11 (printed) and 0.06 (frame element) of this budget, at every dt.)
double residual_budget(const PairRun& r) {
  return 3.0 * r.omega_max * kDuration * r.theta_max * r.theta_max * r.leading;
}

/// Rounding of L and of the torque integral: each step rounds every velocity and position update
/// (relative eps), linearly accumulated: 8 eps per step of the scale, as in test_energy.
double l_rounding(const PairRun& r) { return 8.0 * kEps * static_cast<double>(r.steps) * r.l_scale; }

}  // namespace

// (a) With W the work of F_nc as Verlet moves the spheres, K + U - W = E(0) to the budget above
// (O(dt^2): the closure error falls 4x per halving of dt), for the printed law and for the frame
// element (W = 0) alike; W itself is comparable to U.
TEST(PrintedBeam, EnergyBalanceClosesAtSecondOrder) {
  for (BendingVariant v : {BendingVariant::printed, BendingVariant::euler_bernoulli}) {
    const std::vector<PairRun>& rs = runs(v);
    for (const PairRun& r : rs) {
      EXPECT_LE(r.residual, residual_budget(r)) << bending_variant_name(v) << " dt " << r.dt;
      std::printf("[beam pair %s] dt = %.0e: rest / its budget = %.3f\n", bending_variant_name(v), r.dt,
                  r.residual / residual_budget(r));
      EXPECT_LE(r.closure, r.leading + residual_budget(r)) << bending_variant_name(v) << " dt " << r.dt;
      if (v == BendingVariant::printed) EXPECT_GT(r.w_max, 1e3 * r.closure);  // W is resolved
      else EXPECT_EQ(r.w_engine_max, 0.0);
    }
    // Halving dt: the leading term's maximum changes by the trajectories' difference, their phase
    // error (omega dt)^2 omega T / 24 of the coarser run (Verlet), times 2 for a phase-shifted
    // maximum; the rest by its budget.
    for (std::size_t k = 0; k + 1 < rs.size(); ++k) {
      const double ratio = rs[k].closure / rs[k + 1].closure;
      const double z = rs[k].omega_max * rs[k].dt;
      const double tol = 4.0 * (2.0 * z * z * rs[k].omega_max * kDuration / 24.0 +
                                (residual_budget(rs[k]) + residual_budget(rs[k + 1])) / rs[k + 1].leading);
      std::printf("[beam pair %s] closure(%.0e)/closure(%.0e) = %.4f (4 +- %.3f)\n", bending_variant_name(v),
                  rs[k].dt, rs[k + 1].dt, ratio, tol);
      EXPECT_NEAR(ratio, 4.0, tol) << bending_variant_name(v);
    }
  }
  const PairRun& r = runs(BendingVariant::printed)[1];
  std::printf("[printed pair] W_nc amplitude: max|W_nc| / max U = %.3f, / E0 = %.3f at dt = %.0e\n",
              r.w_max / r.u_max, r.w_max / r.e0, r.dt);
}

// (a) for the engine's own tally Simulation::beam_nonconservative_work_J() (trapezoid of
// F^nc . v with v the velocity the force field sees), against the same budget as the consistent W.
// As of the commit that added the printed law this FAILS with velocity Verlet: the force field sees
// v_{k+1/2} after the drift, so the tally's P_k = F^nc_k . v_{k-1/2} where the displacement of step
// k is dt v_{k+1/2}; the difference, -(dt^2/2) F^nc_k . F_k/m per sphere and step, never changes sign
// (F^nc . F = -|F^nc|^2), so the tally drifts at first order in dt (the run prints the predicted
// bias next to the measured one). Counting the work as the spheres move, W += (F^nc_k +
// F^nc_{k+1})/2 . (x_{k+1} - x_k), is what the test above does and closes at O(dt^2). With Gear
// PC6 the engine's tally closes at O(dt^2) (1.6e-6 -> 3.9e-7 of E0 for dt 1e-9 -> 5e-10).
TEST(PrintedBeam, EngineNonconservativeWorkClosesTheBalance) {
  const std::vector<PairRun>& rs = runs(BendingVariant::printed);
  for (std::size_t k = 0; k < rs.size(); ++k) {
    const PairRun& r = rs[k];
    std::printf("[printed pair engine tally] dt = %.0e: max|K+U-W_engine-E0|/E0 = %.4e (budget %.3e)",
                r.dt, r.closure_engine / r.e0, (r.leading + residual_budget(r)) / r.e0);
    if (k > 0) std::printf(", %.4f x less than at dt = %.0e", rs[k - 1].closure_engine / r.closure_engine, rs[k - 1].dt);
    std::printf("; W_engine - W = %.5e J, predicted bias %.5e J\n", r.engine_minus_consistent, r.predicted_bias);
    EXPECT_LE(r.closure_engine, r.leading + residual_budget(r))
        << "dt " << r.dt << ": W_engine - W_consistent = " << r.engine_minus_consistent
        << " J, the bias -(dt^2/2) sum F_nc.F/m predicts " << r.predicted_bias
        << " J (first order in dt: the power uses v_{k-1/2}, the displacement v_{k+1/2})";
  }
}

// (b) Total angular momentum (orbital m x x v + spin I w, isotropic spheres) changes under the
// printed law by the time integral of the beam's net torque, to rounding; that torque is
// -3EI(b_i+b_j)/L0 to first order; under the frame element L is conserved to rounding.
TEST(PrintedBeam, AngularMomentumChangesByTheNetTorqueIntegral) {
  for (const PairRun& r : runs(BendingVariant::printed)) {
    EXPECT_LE(r.l_vs_torque, l_rounding(r)) << "dt " << r.dt;
    EXPECT_GT(r.l_change, 1e6 * l_rounding(r)) << "dt " << r.dt;  // L is not conserved
    // First-order form, integrated: within the integral of its pointwise error bound plus rounding.
    EXPECT_LE(r.first_order_gap, r.first_order_budget + l_rounding(r)) << "dt " << r.dt;
  }
  for (const PairRun& r : runs(BendingVariant::euler_bernoulli)) {
    EXPECT_LE(r.l_change, l_rounding(r)) << "dt " << r.dt;
    EXPECT_LE(r.l_vs_torque, l_rounding(r)) << "dt " << r.dt;
    std::printf("[euler_bernoulli pair] dt = %.0e: max|L-L0|/scale = %.2e (rounding bound %.2e), "
                "max|N| = %.2e N m\n",
                r.dt, r.l_change / r.l_scale, l_rounding(r) / r.l_scale, r.net_torque_max);
  }
  const PairRun& r = runs(BendingVariant::printed)[1];
  std::printf("[printed pair] dt = %.0e: max|L-L0| = %.4f x (sum m|x||v| + I|w|); L-L0 = int N dt to "
              "%.2e of that scale\n",
              r.dt, r.l_change / r.l_scale, r.l_vs_torque / r.l_scale);
}
