// Beams: massless elastic elements joining two spheres (SPEC §1.2), the breaking rule (P5).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "fragsim/engine/beam_lanes.hpp"
#include "fragsim/engine/particles.hpp"
#include "fragsim/engine/vec.hpp"

namespace fragsim {

/// Structure-of-arrays store of beams. Topology (ends) never changes; breaking clears `intact`.
struct BeamStore {
  std::vector<std::int32_t> end_i, end_j;  ///< particle slots
  std::vector<double> rest_length_m;
  /// Rest frame of the beam (x axis along x_j - x_i) expressed in the body frame of each end:
  /// the current end frame is orientation[end] * rest_frame_*.
  std::vector<Quat> rest_frame_i, rest_frame_j;
  std::vector<double> strain_threshold;      ///< eps_th of (P5), from (P6)
  std::vector<double> rotation_threshold_rad;  ///< theta_th of (P5), from (P6)
  std::vector<std::uint8_t> intact;

  [[nodiscard]] std::size_t size() const { return end_i.size(); }

  /// Adds a beam between slots i and j whose rest state is the current state of `p`.
  std::size_t add_beam_at_rest(const ParticleStore& p, std::int32_t i, std::int32_t j,
                               double strain_threshold, double rotation_threshold_rad);

  /// Resets every beam's rest length and rest frames to the current configuration (SPEC §2.3).
  void reset_rest_state(const ParticleStore& p);

  /// Renumbers ends after a particle reorder (`perm`: new slot k holds old slot perm[k]).
  void renumber_ends(const std::vector<std::size_t>& perm);

  /// Keeps the beams listed in `kept` (in that order), dropping the others.
  void select(const std::vector<std::size_t>& kept);

  [[nodiscard]] std::size_t count_intact() const;
};

/// Circular cross-section of diameter d: A = pi d^2/4, I = pi d^4/64, J = pi d^4/32 (SPEC §1.2).
struct BeamSection {
  double diameter_m;
  [[nodiscard]] double area_m2() const { return std::numbers::pi * diameter_m * diameter_m / 4.0; }
  [[nodiscard]] double second_moment_m4() const {
    const double d2 = diameter_m * diameter_m;
    return std::numbers::pi * d2 * d2 / 64.0;
  }
  [[nodiscard]] double polar_moment_m4() const {
    const double d2 = diameter_m * diameter_m;
    return std::numbers::pi * d2 * d2 / 32.0;
  }
};

/// Quadratic form of the bending energy in the end rotations relative to the chord,
/// U_b = (EI/L) (c_self (|b_i|^2 + |b_j|^2) + c_cross b_i.b_j).
enum class BendingVariant : std::uint8_t {
  /// Consistent Euler–Bernoulli frame element: end moments EI(4Θi+2Θj)/L, EI(2Θi+4Θj)/L,
  /// shear 6EI(Θi+Θj)/L^2 (VALIDATION.md): c_self = 2, c_cross = 2.
  euler_bernoulli = 0,
  /// The study's literal (P3) reading: shear EI(Θi+Θj)/L^2, end moments EI(Θi−Θj)/L plus half the
  /// moment of the shear force, i.e. M_i = EI(1.5Θi − 0.5Θj)/L: c_self = 0.75, c_cross = −0.5.
  /// 2.25 times softer than the frame element for a cantilever tip force (tests/unit/test_beam).
  study_literal = 1,
  /// The study's (P3) exactly as printed: shear Q = 3EI(Θi+Θj)/L^2, end moments
  /// EI(Θi−Θj)/L + Q|r_ij|, i.e. the frame element's moments EI(4Θi+2Θj)/L with half its shear.
  /// It derives from no energy: the beam's net torque τ_i + τ_j + r_ij × F_j = −3EI(b_i+b_j)/L
  /// breaks angular momentum, and the left-out shear does work (BeamLanes::nonconservative_force).
  printed = 2,
};

/// Text names of the variants (parameter files, artifacts).
inline const char* bending_variant_name(BendingVariant v) {
  switch (v) {
    case BendingVariant::euler_bernoulli: return "euler_bernoulli";
    case BendingVariant::study_literal: return "study_literal";
    case BendingVariant::printed: return "printed";
  }
  return "?";
}

/// Loads one beam exerts on its two ends (force on i is -force_on_j).
struct BeamLoad {
  Vec3 force_on_j_N;
  Vec3 torque_on_i_N_m;
  Vec3 torque_on_j_N_m;
};

/// Deformation measures of one beam used by (P5) and diagnostics.
struct BeamDeformation {
  double strain;          ///< eps = (|r_ij| - l0) / l0   (P2)
  double angle_i_rad;     ///< general rotation angle of end i w.r.t. the chord, cos = e_x^i . e_x
  double angle_j_rad;
  double twist_rad;       ///< 2 sin(phi/2) of the relative twist about the chord
};

/// Elastic law of a beam in the co-rotated (chord) frame. Energy
///   U = (EA/2L0)(L−L0)^2 + (GJ/2L0) phi^2 + (EI/L0)(c_s(|b_i|^2+|b_j|^2) + c_c b_i.b_j),
/// b_k = n × a_k (n chord direction, a_k the beam axis carried by end k), phi = 2 n.vec(Q_j Q_i*).
/// Forces and torques are its exact derivatives (tests/unit/test_beam), so the beam conserves
/// energy; to first order in the rotations it is the 3D Euler–Bernoulli frame element.
struct BeamLaw {
  double youngs_modulus_Pa;
  double shear_modulus_Pa;
  BeamSection section;
  BendingVariant variant = BendingVariant::euler_bernoulli;
  /// (P5) first term: true counts compression (eps^2, as printed), false stretching only.
  bool compression_breaks = false;

  /// U's bending form; the printed law's moments are the frame element's (c_s = c_c = 2).
  [[nodiscard]] double bending_c_self() const {
    return variant == BendingVariant::study_literal ? 0.75 : 2.0;
  }
  [[nodiscard]] double bending_c_cross() const {
    return variant == BendingVariant::study_literal ? -0.5 : 2.0;
  }
  /// Fraction of U's bending shear that acts (BeamConstants::shear_factor).
  [[nodiscard]] double shear_factor() const { return variant == BendingVariant::printed ? 0.5 : 1.0; }
  /// Whether the loads are U's exact derivatives (energy and angular momentum conserved).
  [[nodiscard]] bool conservative() const { return variant != BendingVariant::printed; }
  [[nodiscard]] BeamConstants constants() const {
    return {youngs_modulus_Pa * section.area_m2(), shear_modulus_Pa * section.polar_moment_m4(),
            youngs_modulus_Pa * section.second_moment_m4(), bending_c_self(), bending_c_cross(),
            shear_factor(), compression_breaks ? 1.0 : 0.0};
  }

  struct Result {
    BeamLoad load;
    BeamDeformation deformation;
    double energy_J;  ///< U (for the printed law: of its frame-element moments, see above)
    Vec3 nonconservative_force_on_j_N;  ///< the part of load.force_on_j_N not from U
  };

  /// Evaluates one beam from its end positions and current end frames (orientation * rest frame).
  [[nodiscard]] Result evaluate(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                const Quat& frame_j, double rest_length) const;

  /// The hot-loop form: loads, and whether (P5) is met for the given thresholds. The end angles
  /// (two atan2) are only computed when the bound theta <= tan(theta) cannot rule breaking out.
  struct StepResult {
    BeamLoad load;
    bool breaks;
  };
  [[nodiscard]] StepResult evaluate_step(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                         const Quat& frame_j, double rest_length, double eps_th,
                                         double theta_th) const;
};

/// (P5): (eps_c/eps_th)^2 + max(theta_i, theta_j)/theta_th >= 1, eps_c = eps when compression
/// breaks (as printed), max(eps, 0) otherwise. Returns the left side.
inline double breaking_measure(const BeamDeformation& d, double eps_th, double theta_th,
                               bool compression_breaks = false) {
  const double stretch = d.strain > 0.0 || compression_breaks ? d.strain / eps_th : 0.0;
  const double angle = d.angle_i_rad > d.angle_j_rad ? d.angle_i_rad : d.angle_j_rad;
  return stretch * stretch + angle / theta_th;
}

/// Stores quaternion q into lane l of a (w, x, y, z) lane array (beam_lanes.hpp).
template <int W>
inline void put_quat(const Quat& q, double (&lanes)[4][W], int l) {
  lanes[0][l] = q.w();
  lanes[1][l] = q.x();
  lanes[2][l] = q.y();
  lanes[3][l] = q.z();
}

/// End frame orientation * rest_frame, rounded as the force field's batch rounds it (beam_lanes.hpp).
inline Quat end_frame(const Quat& orientation, const Quat& rest_frame) {
  double w, x, y, z;
  quat_product(orientation.w(), orientation.x(), orientation.y(), orientation.z(), rest_frame.w(),
               rest_frame.x(), rest_frame.y(), rest_frame.z(), w, x, y, z);
  return Quat(w, x, y, z);
}

/// (P5) for a beam whose breaking_verdict (beam_lanes.hpp) is verdict_check_angles: the exact end
/// angles theta_k = atan2(|n x a_k|, n . a_k).
inline bool breaks_at_angles(double strain, double sin2_i, double cos_i, double sin2_j, double cos_j,
                             double eps_th, double theta_th, bool compression_breaks) {
  const BeamDeformation d{strain, std::atan2(std::sqrt(sin2_i), cos_i),
                          std::atan2(std::sqrt(sin2_j), cos_j), 0.0};
  return breaking_measure(d, eps_th, theta_th, compression_breaks) >= 1.0;
}

/// (P5) for lane l of a batch evaluated by evaluate_batch with constants `c`.
inline bool lane_breaks(const BeamBatch& batch, int l, const BeamConstants& c) {
  const auto verdict = static_cast<BeamVerdict>(batch.verdict[l]);
  return verdict == verdict_breaks ||
         (verdict == verdict_check_angles &&
          breaks_at_angles(batch.strain[l], batch.sin2_i[l], batch.cos_i[l], batch.sin2_j[l],
                           batch.cos_j[l], batch.strain_threshold[l], batch.rotation_threshold_rad[l],
                           c.compression_breaks != 0.0));
}

/// Which term of (P5) dominated when a beam broke.
/// compression: the (P5) strain term dominated with eps < 0 (only when compression breaks).
enum class BreakMode : std::uint8_t { stretching = 0, bending = 1, compression = 2 };

inline BreakMode dominant_break_mode(const BeamDeformation& d, double eps_th, double theta_th,
                                     bool compression_breaks = false) {
  const double stretch = d.strain > 0.0 || compression_breaks ? d.strain / eps_th : 0.0;
  const double angle = d.angle_i_rad > d.angle_j_rad ? d.angle_i_rad : d.angle_j_rad;
  if (stretch * stretch < angle / theta_th) return BreakMode::bending;
  return d.strain < 0.0 && compression_breaks ? BreakMode::compression : BreakMode::stretching;
}

}  // namespace fragsim
