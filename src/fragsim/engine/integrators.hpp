// Time integrators for translation and quaternion rotation (SPEC §1.4).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fragsim/engine/particles.hpp"

namespace fragsim {

enum class IntegratorKind : std::uint8_t { velocity_verlet = 0, gear_pc6 = 1 };

std::string_view to_string(IntegratorKind k);
IntegratorKind integrator_from_string(std::string_view name);  ///< "verlet" | "gear_pc6"

/// Largest stable omega*dt of the integrator on x'' = -omega^2 x (undamped).
/// Verlet: 2 (exact). Gear PC6 with the corrector below: the spectral radius of its step matrix
/// exceeds 1 above omega*dt = 0.31297 (computed from the amplification matrix; the limit used is
/// 0.3129; see
/// tests/validation/test_integrators and docs/model.md). Growth just above it is slow (~1e-5 per step at
/// 0.4), which is why "about 0.48" is sometimes quoted as the practical limit.
double stability_limit_omega_dt(IntegratorKind k);

/// An integrator's state beyond the particle store, opaque to whoever keeps it (a checkpoint):
/// named per-sphere rows of doubles. Empty for velocity Verlet (the store is its whole state) and
/// for a Gear integrator that has not started.
struct IntegratorState {
  struct Rows {
    std::string name;             ///< unique within the state, e.g. "translation_0"
    std::string units;            ///< SI unit text of the values
    int width = 0;                ///< doubles per sphere
    std::vector<double> values;   ///< sphere by sphere, `width` each
  };
  std::vector<Rows> arrays;
  [[nodiscard]] bool empty() const { return arrays.empty(); }
};

/// Kick–drift–kick velocity Verlet; rotation q <- exp(w dt/2) q with the space-frame w
/// (for spheres wdot = tau/I, no gyroscopic term). Second order.
class VelocityVerlet {
 public:
  void pre_force(ParticleStore& p, double dt) const;   ///< half kick, drift
  /// Half kick; returns the first sphere whose state is not finite afterwards (-1: none), checked
  /// in the same pass.
  std::int64_t post_force(ParticleStore& p, double dt) const;
};

/// Sixth-order (6-value) Gear predictor–corrector for x'' = a and for the quaternion's
/// second-order equation qddot = (1/2) q (wdot_b, 0) - |qdot|^2 q (Rapaport 2004, §8;
/// VALIDATION.md). History (scaled derivatives r_k = x^(k) dt^k / k!) is owned here.
class GearPC6 {
 public:
  static constexpr std::array<double, 6> corrector{3.0 / 16.0, 251.0 / 360.0, 1.0,
                                                   11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0};

  [[nodiscard]] bool initialized() const { return !rx_[0].empty(); }
  /// Starts the history from the store's state and its current forces: r_0..r_2 exact,
  /// r_3..r_5 zero (exact for a torque-free spin). Simulation refines r_3..r_5 (start-up).
  void initialize(ParticleStore& p, double dt);
  /// Resets r_0..r_2 from the store and its forces, keeping r_3..r_5.
  void reseed_low_orders(ParticleStore& p, double dt);
  /// Reverses the direction of time (negates the odd scaled derivatives; the store's velocities
  /// follow).
  void reverse_time(ParticleStore& p, double dt);
  /// Whether sphere i's stored state is the one the last correction wrote (bitwise).
  [[nodiscard]] bool store_matches_history(const ParticleStore& p, std::size_t i, double dt) const;
  /// Predicts; writes the predicted state to p. With `store_may_have_changed`, first re-seeds the
  /// history of every sphere whose store no longer matches it (store_matches_history).
  void pre_force(ParticleStore& p, double dt, bool store_may_have_changed = true);
  /// Corrects with the forces at the prediction; returns the first sphere whose state is not
  /// finite afterwards (-1: none), checked in the same pass.
  std::int64_t post_force(ParticleStore& p, double dt);

  /// The history as an opaque state (empty before initialize), and back: load throws
  /// std::invalid_argument for a state this integrator did not save (names, widths, sizes).
  [[nodiscard]] IntegratorState save() const;
  void load(const IntegratorState& state, std::size_t n_spheres);

  /// Raw history: rx[k][i] and rq[k][i].
  std::array<std::vector<Vec3>, 6>& translation_history() { return rx_; }
  std::array<std::vector<Vec4>, 6>& rotation_history() { return rq_; }
  const std::array<std::vector<Vec3>, 6>& translation_history() const { return rx_; }
  const std::array<std::vector<Vec4>, 6>& rotation_history() const { return rq_; }

 private:
  void seed(ParticleStore& p, std::size_t i, double dt, bool keep_higher);
  std::array<std::vector<Vec3>, 6> rx_;
  std::array<std::vector<Vec4>, 6> rq_;
};

/// Whether sphere i's position, velocity and angular velocity are finite.
inline bool sphere_state_finite(const ParticleStore& p, std::size_t i) {
  return all_finite(p.position_m[i]) && all_finite(p.velocity_m_s[i]) && all_finite(p.angular_velocity_rad_s[i]);
}

/// Index of the first sphere whose position, velocity or angular velocity is not finite; -1 if none.
std::int64_t first_non_finite(const ParticleStore& p);

}  // namespace fragsim
