// Analytic validation of the beam law (SPEC (P2)–(P4), §1.2) in statics: a cantilever of one beam
// and a straight chain of N beams, clamped at sphere 0, loaded at the tip, against the
// Euler–Bernoulli cantilever formulas (VALIDATION.md "The 3D Euler–Bernoulli frame element"):
//   axial F      -> u = F L/(EA)
//   tip force F  -> v = F L^3/(3EI), theta = F L^2/(2EI)      (and along the chain, exact at nodes:
//                   v(x) = F x^2 (3L - x)/(6EI), theta(x) = F x (2L - x)/(2EI))
//   tip moment M -> theta = M L/(EI), v = M L^2/(2EI)          (theta(x) = M x/EI, v(x) = M x^2/(2EI))
//   torque T     -> phi = T L/(GJ)                            (phi(x) = T x/(GJ))
// with L the total length N l0. The cubic Hermite element is exact at the nodes for nodal loads,
// so the chain must match the continuous cantilever of length N l0 at every sphere.
//
// Method. The engine has no external-load hook, so the static equilibrium is solved here: the
// unknowns are the 6 DOF of every free sphere (displacement, and a space-frame rotation vector
// phi applied as q = exp(phi) q0); the residual is the engine's own assembled load
// (ForceField::compute, which runs BeamLaw on every beam and sums the loads on each sphere) plus
// the external tip load; Newton's method with a central finite-difference Jacobian drives it to
// zero. Why Newton rather than damped dynamics: it converges in a few iterations to round-off,
// and the converged state does not depend on the Jacobian's accuracy (a finite-difference error
// in J only slows convergence; the solution is where the engine's residual vanishes), so no
// relaxation-time or drag error enters the comparison.
//
// Error budget. Loads are sized so that rotations are ~1e-4 rad and strains ~1e-4. The co-rotated
// law is the EB element to first order; the geometric nonlinearity is relative O(theta^2) ~ 1e-8,
// the Newton stop (residual at its round-off floor, < 1e-7 of the load, see solve_cantilever) adds
// < 1e-7, round-off in positions (5e-4 m with displacements of 5e-8 m) ~1e-12. The assertions use 1e-6 relative, far inside the task's 0.5 %
// and still large against the expected 1e-8; components that must vanish by symmetry are held to
// 1e-9 of the main response.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "fragsim/engine/beams.hpp"
#include "fragsim/engine/forces.hpp"
#include "fragsim/engine/lattice.hpp"
#include "fragsim/engine/particles.hpp"
#include "support/study_constants.hpp"

using namespace fragsim;
using namespace fragsim::test;  // the study's constants (support/study_constants.hpp)

namespace {

// The study's beams and spheres (SPEC §3): support/study_constants.hpp.

BeamLaw study_law(BendingVariant v = BendingVariant::euler_bernoulli) {
  BeamLaw law{kBeamYoungsModulus_Pa, kBeamShearModulus_Pa, BeamSection{kBeamDiameter_m}};
  law.variant = v;
  return law;
}

struct TipLoad {
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
};

/// Equilibrium of a straight chain of n_beams beams along +x, sphere 0 clamped, load on the last.
struct StaticSolution {
  std::vector<Vec3> displacement;  ///< per sphere, from the rest position
  std::vector<Vec3> rotation;      ///< per sphere, space-frame rotation vector from the rest orientation
  int iterations = 0;
  double residual = 0.0;  ///< final max |residual| scaled by the load
  bool converged = false;
};

StaticSolution solve_cantilever(int n_beams, const BeamLaw& law, const TipLoad& load) {
  BondedSpecimen s = straight_chain(n_beams + 1, kBeamLength_m, kR1_m, kDensity_kg_m3);
  ParticleStore& p = s.particles;
  p.mobility[0] = Mobility::driven;  // the clamp: never moved by the solver
  ForceModel model;
  model.beams = law;
  model.breaking = false;
  ForceField field(model, p, s.beams, 0.1 * kR1_m);

  const int n_free = n_beams;  // spheres 1..n_beams
  const int n_dof = 6 * n_free;
  const std::vector<Vec3> x0 = p.position_m;
  const std::vector<Quat> q0 = p.orientation;
  const double length = n_beams * kBeamLength_m;
  // DOF scaling: translations in units of L, so both blocks are O(rotation).
  auto apply = [&](const Eigen::VectorXd& u) {
    for (int k = 0; k < n_free; ++k) {
      const int sphere = k + 1;
      p.position_m[sphere] = x0[sphere] + length * u.segment<3>(6 * k);
      p.orientation[sphere] = (quat_from_rotation_vector(u.segment<3>(6 * k + 3)) * q0[sphere]).normalized();
    }
  };
  const double force_scale = std::max(load.force.norm(), load.moment.norm() / length);
  // Residual, scaled: forces by force_scale, torques by force_scale * L.
  auto residual = [&](const Eigen::VectorXd& u) {
    apply(u);
    field.update_neighbors(p);
    field.compute(p, s.beams, 0.0, nullptr);
    Eigen::VectorXd r(n_dof);
    for (int k = 0; k < n_free; ++k) {
      const int sphere = k + 1;
      Vec3 f = p.force_N[sphere], t = p.torque_N_m[sphere];
      if (sphere == n_beams) {
        f += load.force;
        t += load.moment;
      }
      r.segment<3>(6 * k) = f / force_scale;
      r.segment<3>(6 * k + 3) = t / (force_scale * length);
    }
    return r;
  };

  // Newton until the residual reaches its round-off floor. That floor is set by the axial
  // stiffness: one ulp of a position (~2.2e-16 x 2.5e-3 m) times EA/l0 = 2.4e6 N/m is ~1e-12 N,
  // i.e. ~2e-9 of the smallest load used here (a bending tip force of 6e-4 N on 5 beams). Iterate
  // while the residual still falls by 2x, keep the best iterate, and call it converged below 1e-7
  // (50x that floor). A residual r (in units of the load) moves the solution by at most ~r
  // relative in the compliant directions, so 1e-7 stays 10x inside kRelTol.
  StaticSolution out;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n_dof);
  Eigen::VectorXd best_u = u;
  double best = std::numeric_limits<double>::infinity();
  const double h = 1e-7;  // FD step in rad (and in units of L): ~1e-3 of the response
  for (out.iterations = 0; out.iterations < 30; ++out.iterations) {
    const Eigen::VectorXd r = residual(u);
    const double norm = r.cwiseAbs().maxCoeff();
    if (norm < best) {
      const bool stalled = norm > 0.5 * best;
      best = norm;
      best_u = u;
      if (stalled || norm < 1e-13) break;
    } else {
      break;
    }
    Eigen::MatrixXd jac(n_dof, n_dof);
    for (int c = 0; c < n_dof; ++c) {
      Eigen::VectorXd up = u, um = u;
      up[c] += h;
      um[c] -= h;
      jac.col(c) = (residual(up) - residual(um)) / (2.0 * h);
    }
    u -= jac.fullPivLu().solve(r);
  }
  u = best_u;
  out.residual = best;
  out.converged = best < 1e-7;
  apply(u);
  out.displacement.resize(p.size());
  out.rotation.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    out.displacement[k] = p.position_m[k] - x0[k];
    const Eigen::AngleAxisd aa(p.orientation[k] * q0[k].conjugate());
    out.rotation[k] = aa.angle() * aa.axis();
  }
  return out;
}

struct Section {
  double EA, EI, GJ;
};
Section section_stiffness() {
  const BeamSection s{kBeamDiameter_m};
  return {kBeamYoungsModulus_Pa * s.area_m2(), kBeamYoungsModulus_Pa * s.second_moment_m4(), kBeamShearModulus_Pa * s.polar_moment_m4()};
}

constexpr double kRelTol = 1e-6;   // see the error budget at the top (task bound: 5e-3)
constexpr double kZeroTol = 1e-9;  // symmetry-forbidden components, relative to the main response

void expect_rel(double measured, double theory, const char* what, int sphere) {
  const double rel = measured / theory - 1.0;
  EXPECT_NEAR(rel, 0.0, kRelTol) << what << " at sphere " << sphere << ": " << measured << " vs "
                                  << theory;
}

void report(const char* label, int n_beams, const char* what, double measured, double theory) {
  std::printf("[%s, %d beam%s] %s = %.9e (theory %.9e, rel %+.2e)\n", label, n_beams,
              n_beams == 1 ? "" : "s", what, measured, theory, measured / theory - 1.0);
}

class BeamStaticsCantilever : public ::testing::TestWithParam<int> {};

TEST_P(BeamStaticsCantilever, AxialStiffnessIsEAoverL) {
  const int n = GetParam();
  const Section sec = section_stiffness();
  const double L = n * kBeamLength_m;
  const double F = 1e-4 * sec.EA;  // strain 1e-4
  const StaticSolution sol = solve_cantilever(n, study_law(), TipLoad{Vec3(F, 0, 0), Vec3::Zero()});
  ASSERT_TRUE(sol.converged) << "residual " << sol.residual;
  report("axial", n, "tip u", sol.displacement[n].x(), F * L / sec.EA);
  report("axial", n, "stiffness F/u", F / sol.displacement[n].x(), sec.EA / L);
  for (int k = 1; k <= n; ++k) {
    const double x = k * kBeamLength_m;
    expect_rel(sol.displacement[k].x(), F * x / sec.EA, "u (P2)", k);  // (P2): F = EA eps
    EXPECT_LT(sol.displacement[k].tail<2>().norm(), kZeroTol * sol.displacement[k].x());
    EXPECT_LT(sol.rotation[k].norm() * L, kZeroTol * sol.displacement[k].x());
  }
}

/// Tip force in y (x–y plane) and in z (x–z plane, where theta_y = -dw/dx: the sign flip of the
/// w–phi_y coupling in VALIDATION.md).
TEST_P(BeamStaticsCantilever, TipForceDeflectionAndRotation) {
  const int n = GetParam();
  const Section sec = section_stiffness();
  const double L = n * kBeamLength_m;
  const double F = 2.0 * sec.EI * 1e-4 / (L * L);  // tip rotation 1e-4 rad
  for (int axis : {1, 2}) {
    Vec3 force = Vec3::Zero();
    force[axis] = F;
    const StaticSolution sol = solve_cantilever(n, study_law(), TipLoad{force, Vec3::Zero()});
    ASSERT_TRUE(sol.converged) << "residual " << sol.residual;
    const int rot_axis = axis == 1 ? 2 : 1;
    const double sign = axis == 1 ? 1.0 : -1.0;  // theta_z = +dv/dx, theta_y = -dw/dx
    const char* label = axis == 1 ? "tip force y" : "tip force z";
    report(label, n, "tip deflection", sol.displacement[n][axis], F * L * L * L / (3.0 * sec.EI));
    report(label, n, "tip rotation", sign * sol.rotation[n][rot_axis], F * L * L / (2.0 * sec.EI));
    for (int k = 1; k <= n; ++k) {
      const double x = k * kBeamLength_m;
      // (P3), EB element exact at the nodes.
      expect_rel(sol.displacement[k][axis], F * x * x * (3.0 * L - x) / (6.0 * sec.EI), "deflection", k);
      expect_rel(sign * sol.rotation[k][rot_axis], F * x * (2.0 * L - x) / (2.0 * sec.EI), "rotation", k);
      const double v = std::abs(sol.displacement[k][axis]);
      EXPECT_LT(std::abs(sol.displacement[k][3 - axis]), kZeroTol * v) << "out-of-plane deflection";
      EXPECT_LT(std::abs(sol.rotation[k][axis]) * L, kZeroTol * v) << "out-of-plane rotation";
      EXPECT_LT(std::abs(sol.rotation[k][0]) * L, kZeroTol * v) << "twist under bending";
      // The chord keeps its length (no axial load): the tip only moves back by ~ L theta^2/2.
      EXPECT_LT(std::abs(sol.displacement[k].x()), 1e-3 * v) << "axial shortening must be 2nd order";
    }
  }
}

TEST_P(BeamStaticsCantilever, TipMomentRotationAndDeflection) {
  const int n = GetParam();
  const Section sec = section_stiffness();
  const double L = n * kBeamLength_m;
  const double M = sec.EI * 1e-4 / L;  // tip rotation 1e-4 rad
  for (int axis : {2, 1}) {  // moment about z bends in x–y; about y bends in x–z
    Vec3 moment = Vec3::Zero();
    moment[axis] = M;
    const StaticSolution sol = solve_cantilever(n, study_law(), TipLoad{Vec3::Zero(), moment});
    ASSERT_TRUE(sol.converged) << "residual " << sol.residual;
    const int defl_axis = axis == 2 ? 1 : 2;
    const double sign = axis == 2 ? 1.0 : -1.0;  // v = +M x^2/2EI for M_z, w = -M x^2/2EI for M_y
    const char* label = axis == 2 ? "tip moment z" : "tip moment y";
    report(label, n, "tip rotation", sol.rotation[n][axis], M * L / sec.EI);
    report(label, n, "tip deflection", sign * sol.displacement[n][defl_axis], M * L * L / (2.0 * sec.EI));
    for (int k = 1; k <= n; ++k) {
      const double x = k * kBeamLength_m;
      expect_rel(sol.rotation[k][axis], M * x / sec.EI, "rotation", k);
      expect_rel(sign * sol.displacement[k][defl_axis], M * x * x / (2.0 * sec.EI), "deflection", k);
      const double th = std::abs(sol.rotation[k][axis]);
      EXPECT_LT(std::abs(sol.rotation[k][3 - axis]), kZeroTol * th) << "out-of-plane rotation";
      EXPECT_LT(std::abs(sol.rotation[k][0]), kZeroTol * th) << "twist under bending";
    }
  }
}

TEST_P(BeamStaticsCantilever, TwistIsTLoverGJ) {
  const int n = GetParam();
  const Section sec = section_stiffness();
  const double L = n * kBeamLength_m;
  const double T = sec.GJ * 1e-4 / L;  // twist 1e-4 rad
  const StaticSolution sol = solve_cantilever(n, study_law(), TipLoad{Vec3::Zero(), Vec3(T, 0, 0)});
  ASSERT_TRUE(sol.converged) << "residual " << sol.residual;
  report("torque", n, "tip twist", sol.rotation[n].x(), T * L / sec.GJ);
  report("torque", n, "torsional stiffness T/phi", T / sol.rotation[n].x(), sec.GJ / L);
  for (int k = 1; k <= n; ++k) {
    const double x = k * kBeamLength_m;
    expect_rel(sol.rotation[k].x(), T * x / sec.GJ, "twist (P4)", k);
    const double phi = sol.rotation[k].x();
    EXPECT_LT(sol.rotation[k].tail<2>().norm(), kZeroTol * phi);
    EXPECT_LT(sol.displacement[k].norm(), kZeroTol * phi * L);
  }
}

INSTANTIATE_TEST_SUITE_P(BeamStatics, BeamStaticsCantilever, ::testing::Values(1, 5),
                         [](const auto& info) { return std::to_string(info.param) + "beams"; });

/// How the study's literal (P3) differs from the frame element (beams.hpp, BendingVariant): with
/// U_b = (EI/L)(c_s(|b_i|^2 + |b_j|^2) + c_c b_i.b_j) and end i clamped, minimising U - F v over the
/// chord angle alpha = v/L and the tip rotation theta gives theta = alpha (1 + c_c/(2 c_s)) and
/// v = F L^3 / (EI (2 c_s - c_c^2/(2 c_s))). Frame element (2, 2): v = F L^3/(3EI), theta = F L^2/(2EI).
/// Literal (0.75, -0.5): v = F L^3/(1.3333 EI), 2.25 times softer, but the same tip rotation F L^2/(2EI).
TEST(BeamStaticsVariant, StudyLiteralIsSofterInDeflectionSameTipRotation) {
  const Section sec = section_stiffness();
  const double L = kBeamLength_m;
  const double F = 2.0 * sec.EI * 1e-4 / (L * L);
  const StaticSolution eb = solve_cantilever(1, study_law(), TipLoad{Vec3(0, F, 0), Vec3::Zero()});
  const StaticSolution lit =
      solve_cantilever(1, study_law(BendingVariant::study_literal), TipLoad{Vec3(0, F, 0), Vec3::Zero()});
  ASSERT_TRUE(eb.converged && lit.converged);
  const double c_s = 0.75, c_c = -0.5;
  const double v_lit = F * L * L * L / (sec.EI * (2.0 * c_s - c_c * c_c / (2.0 * c_s)));
  report("study_literal tip force", 1, "tip deflection", lit.displacement[1].y(), v_lit);
  report("study_literal tip force", 1, "tip rotation", lit.rotation[1].z(), F * L * L / (2.0 * sec.EI));
  std::printf("[study_literal vs frame element] deflection ratio %.6f (theory 2.25)\n",
              lit.displacement[1].y() / eb.displacement[1].y());
  expect_rel(lit.displacement[1].y(), v_lit, "literal deflection", 1);
  expect_rel(lit.rotation[1].z(), F * L * L / (2.0 * sec.EI), "literal rotation", 1);
  EXPECT_NEAR(lit.displacement[1].y() / eb.displacement[1].y(), 2.25, 2.25 * kRelTol);
}

}  // namespace
