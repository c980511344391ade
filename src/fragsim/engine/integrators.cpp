#include "fragsim/engine/integrators.hpp"

#include <stdexcept>
#include <string>

namespace fragsim {

std::string_view to_string(IntegratorKind k) {
  return k == IntegratorKind::velocity_verlet ? "verlet" : "gear_pc6";
}

IntegratorKind integrator_from_string(std::string_view name) {
  if (name == "verlet") return IntegratorKind::velocity_verlet;
  if (name == "gear_pc6") return IntegratorKind::gear_pc6;
  throw std::invalid_argument("unknown integrator '" + std::string(name) +
                              "' (expected \"verlet\" or \"gear_pc6\")");
}

double stability_limit_omega_dt(IntegratorKind k) {
  return k == IntegratorKind::velocity_verlet ? 2.0 : 0.3129;  // boundary 0.31297, rounded down
}

void VelocityVerlet::pre_force(ParticleStore& p, double dt) const {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const double half = 0.5 * dt;
#pragma omp parallel for schedule(static) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    if (p.mobility[i] == Mobility::free) {
      p.velocity_m_s[i] += (half / p.mass_kg[i]) * p.force_N[i];
      p.angular_velocity_rad_s[i] += (half / p.inertia_kg_m2[i]) * p.torque_N_m[i];
      p.orientation[i] = (quat_from_rotation_vector(dt * p.angular_velocity_rad_s[i]) * p.orientation[i])
                             .normalized();
    }
    p.position_m[i] += dt * p.velocity_m_s[i];
  }
}

std::int64_t VelocityVerlet::post_force(ParticleStore& p, double dt) const {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const double half = 0.5 * dt;
  std::int64_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    if (p.mobility[i] == Mobility::free) {
      p.velocity_m_s[i] += (half / p.mass_kg[i]) * p.force_N[i];
      p.angular_velocity_rad_s[i] += (half / p.inertia_kg_m2[i]) * p.torque_N_m[i];
    }
    if (!sphere_state_finite(p, static_cast<std::size_t>(i))) first_bad = std::min(first_bad, i);
  }
  return first_bad == n ? -1 : first_bad;
}

namespace {
Quat as_quat(const Vec4& c) { return Quat(c[3], c[0], c[1], c[2]); }

/// qdot = (1/2) (w_s, 0) q for a space-frame angular velocity.
Vec4 quat_rate(const Quat& q, const Vec3& w_space) {
  return 0.5 * (Quat(0.0, w_space.x(), w_space.y(), w_space.z()) * q).coeffs();
}

/// qddot = (1/2) q (wdot_b, 0) - |qdot|^2 q, wdot_b = R^T tau / I (isotropic sphere).
Vec4 quat_acceleration(const Quat& q, const Vec4& qdot, const Vec3& torque, double inertia) {
  const Vec3 wdot_body = q.conjugate() * (torque / inertia);
  const Vec4 first = 0.5 * (q * Quat(0.0, wdot_body.x(), wdot_body.y(), wdot_body.z())).coeffs();
  return first - qdot.squaredNorm() * q.coeffs();
}

/// Space-frame angular velocity from q and qdot: w_s = 2 vec(qdot q*).
Vec3 angular_velocity_from(const Quat& q, const Vec4& qdot) {
  return 2.0 * (as_quat(qdot) * q.conjugate()).vec();
}
}  // namespace

void GearPC6::initialize(ParticleStore& p, double dt) {
  const std::size_t n = p.size();
  for (auto& a : rx_) a.assign(n, Vec3::Zero());
  for (auto& a : rq_) a.assign(n, Vec4::Zero());
  for (std::size_t i = 0; i < n; ++i) seed(p, i, dt, false);
}

void GearPC6::seed(ParticleStore& p, std::size_t i, double dt, bool keep_higher) {
  rx_[0][i] = p.position_m[i];
  rx_[1][i] = dt * p.velocity_m_s[i];
  if (!keep_higher)
    for (int k = 2; k < 6; ++k) rx_[k][i].setZero();
  const Quat& q = p.orientation[i];
  const Vec3& w = p.angular_velocity_rad_s[i];
  // Torque-free rotation at constant w_s: q^(k) = W^k q with W = (1/2)(w_s, 0) from the left, so
  // the scaled derivatives are r_k = (dt^k / k!) W^k q (exact for a free spin; the torque enters
  // r_2 below). Leaving r_3..r_5 at zero would make the start second-order accurate.
  const Quat W(0.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
  Quat power = q;
  double scale = 1.0;
  for (int k = 0; k < (keep_higher ? 2 : 6); ++k) {
    rq_[k][i] = scale * power.coeffs();
    power = W * power;
    scale *= dt / (k + 1);
  }
  if (p.mobility[i] == Mobility::free) {
    rx_[2][i] = (0.5 * dt * dt / p.mass_kg[i]) * p.force_N[i];
    const Vec4 qdot = quat_rate(q, w);
    rq_[2][i] = (0.5 * dt * dt) * quat_acceleration(q, qdot, p.torque_N_m[i], p.inertia_kg_m2[i]);
  }
  // The store holds what the history implies (v and w may move by an ulp), so that
  // store_matches_history() tells a change from outside from this one.
  p.velocity_m_s[i] = rx_[1][i] / dt;
  p.angular_velocity_rad_s[i] = angular_velocity_from(q, rq_[1][i] / dt);
}

void GearPC6::reseed_low_orders(ParticleStore& p, double dt) {
  for (std::size_t i = 0; i < p.size(); ++i) seed(p, i, dt, true);
}

void GearPC6::reverse_time(ParticleStore& p, double dt) {
  for (int k = 1; k < 6; k += 2) {  // t -> -t flips the odd derivatives
    for (auto& r : rx_[k]) r = -r;
    for (auto& r : rq_[k]) r = -r;
  }
  for (std::size_t i = 0; i < p.size(); ++i) {  // the store follows (see store_matches_history)
    if (p.mobility[i] != Mobility::free) continue;
    p.velocity_m_s[i] = rx_[1][i] / dt;
    p.angular_velocity_rad_s[i] = angular_velocity_from(p.orientation[i], rq_[1][i] / dt);
  }
}

bool GearPC6::store_matches_history(const ParticleStore& p, std::size_t i, double dt) const {
  if (p.position_m[i] != rx_[0][i] || p.velocity_m_s[i] != rx_[1][i] / dt) return false;
  if (p.orientation[i].coeffs() != rq_[0][i]) return false;
  return p.angular_velocity_rad_s[i] == angular_velocity_from(p.orientation[i], rq_[1][i] / dt);
}

void GearPC6::pre_force(ParticleStore& p, double dt, bool store_may_have_changed) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    if (p.mobility[i] != Mobility::free) {
      p.position_m[i] += dt * p.velocity_m_s[i];
      rx_[0][i] = p.position_m[i];
      rx_[1][i] = dt * p.velocity_m_s[i];
      continue;
    }
    // The store was changed since the last correction (a scene set a velocity, say): restart
    // this sphere's history from the store, as at initialisation.
    if (store_may_have_changed && !store_matches_history(p, static_cast<std::size_t>(i), dt))
      seed(p, static_cast<std::size_t>(i), dt, false);
    // Predictor: r_k <- sum_{j>=k} C(j,k) r_j (Pascal triangle), applied in place top-down.
    auto predict = [](auto& r0, auto& r1, auto& r2, auto& r3, auto& r4, const auto& r5) {
      r0 += r1 + r2 + r3 + r4 + r5;
      r1 += 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5;
      r2 += 3.0 * r3 + 6.0 * r4 + 10.0 * r5;
      r3 += 4.0 * r4 + 10.0 * r5;
      r4 += 5.0 * r5;
    };
    predict(rx_[0][i], rx_[1][i], rx_[2][i], rx_[3][i], rx_[4][i], rx_[5][i]);
    predict(rq_[0][i], rq_[1][i], rq_[2][i], rq_[3][i], rq_[4][i], rq_[5][i]);
    p.position_m[i] = rx_[0][i];
    p.velocity_m_s[i] = rx_[1][i] / dt;
    const Quat q = as_quat(rq_[0][i]).normalized();
    p.orientation[i] = q;
    p.angular_velocity_rad_s[i] = angular_velocity_from(q, rq_[1][i] / dt);
  }
}

std::int64_t GearPC6::post_force(ParticleStore& p, double dt) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const double h2 = 0.5 * dt * dt;
  std::int64_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i) {
    if (p.mobility[i] != Mobility::free) {
      if (!sphere_state_finite(p, static_cast<std::size_t>(i))) first_bad = std::min(first_bad, i);
      continue;
    }
    const Vec3 dx = (h2 / p.mass_kg[i]) * p.force_N[i] - rx_[2][i];
    const Quat q_pred = p.orientation[i];
    const Vec4 qdot_pred = rq_[1][i] / dt;
    const Vec4 dq = h2 * quat_acceleration(q_pred, qdot_pred, p.torque_N_m[i], p.inertia_kg_m2[i]) -
                    rq_[2][i];
    for (int k = 0; k < 6; ++k) {
      rx_[k][i] += corrector[k] * dx;
      rq_[k][i] += corrector[k] * dq;
    }
    rq_[0][i].normalize();
    p.position_m[i] = rx_[0][i];
    p.velocity_m_s[i] = rx_[1][i] / dt;
    const Quat q = as_quat(rq_[0][i]);
    p.orientation[i] = q;
    p.angular_velocity_rad_s[i] = angular_velocity_from(q, rq_[1][i] / dt);
    if (!sphere_state_finite(p, static_cast<std::size_t>(i))) first_bad = std::min(first_bad, i);
  }
  return first_bad == n ? -1 : first_bad;
}

std::int64_t first_non_finite(const ParticleStore& p) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  std::int64_t first = n;
#pragma omp parallel for schedule(static) reduction(min : first) if (n >= kMinParallelLoop)
  for (std::int64_t i = 0; i < n; ++i)
    if (!sphere_state_finite(p, static_cast<std::size_t>(i))) first = std::min(first, i);
  return first == n ? -1 : first;
}

IntegratorState GearPC6::save() const {
  IntegratorState state;
  if (!initialized()) return state;
  for (std::size_t k = 0; k < rx_.size(); ++k) {
    IntegratorState::Rows t{"translation_" + std::to_string(k), "m", 3, {}};  // r_k = x^(k) dt^k / k!
    for (const Vec3& v : rx_[k]) t.values.insert(t.values.end(), v.data(), v.data() + 3);
    IntegratorState::Rows q{"rotation_" + std::to_string(k), "1", 4, {}};
    for (const Vec4& v : rq_[k]) q.values.insert(q.values.end(), v.data(), v.data() + 4);
    state.arrays.push_back(std::move(t));
    state.arrays.push_back(std::move(q));
  }
  return state;
}

void GearPC6::load(const IntegratorState& state, std::size_t n_spheres) {
  *this = GearPC6{};
  if (state.empty()) return;
  if (state.arrays.size() != 2 * rx_.size())
    throw std::invalid_argument("Gear PC6 state: expected " + std::to_string(2 * rx_.size()) + " arrays, got " +
                                std::to_string(state.arrays.size()));
  for (std::size_t k = 0; k < rx_.size(); ++k) {
    const IntegratorState::Rows& t = state.arrays[2 * k];
    const IntegratorState::Rows& q = state.arrays[2 * k + 1];
    if (t.name != "translation_" + std::to_string(k) || t.width != 3 || t.values.size() != 3 * n_spheres ||
        q.name != "rotation_" + std::to_string(k) || q.width != 4 || q.values.size() != 4 * n_spheres)
      throw std::invalid_argument("Gear PC6 state: arrays '" + t.name + "' and '" + q.name +
                                  "' are not this integrator's order " + std::to_string(k) + " for " +
                                  std::to_string(n_spheres) + " spheres");
    rx_[k].resize(n_spheres);
    rq_[k].resize(n_spheres);
    for (std::size_t i = 0; i < n_spheres; ++i) {
      rx_[k][i] = Vec3(t.values[3 * i], t.values[3 * i + 1], t.values[3 * i + 2]);
      rq_[k][i] = Vec4(q.values[4 * i], q.values[4 * i + 1], q.values[4 * i + 2], q.values[4 * i + 3]);
    }
  }
}

}  // namespace fragsim
