#include "fragsim/engine/beams.hpp"

#include <cmath>
#include <stdexcept>

namespace fragsim {

namespace {
Quat beam_frame_along(const Vec3& chord) {
  return Quat::FromTwoVectors(Vec3::UnitX(), chord.normalized());
}
}  // namespace

std::size_t BeamStore::add_beam_at_rest(const ParticleStore& p, std::int32_t i, std::int32_t j,
                                        double eps_th, double theta_th) {
  if (i == j) throw std::invalid_argument("beam joins a sphere to itself");
  const Vec3 chord = p.position_m[j] - p.position_m[i];
  const Quat frame = beam_frame_along(chord);
  end_i.push_back(i);
  end_j.push_back(j);
  rest_length_m.push_back(chord.norm());
  rest_frame_i.push_back(p.orientation[i].conjugate() * frame);
  rest_frame_j.push_back(p.orientation[j].conjugate() * frame);
  strain_threshold.push_back(eps_th);
  rotation_threshold_rad.push_back(theta_th);
  intact.push_back(1);
  return size() - 1;
}

void BeamStore::reset_rest_state(const ParticleStore& p) {
  for (std::size_t b = 0; b < size(); ++b) {
    const Vec3 chord = p.position_m[end_j[b]] - p.position_m[end_i[b]];
    const Quat frame = beam_frame_along(chord);
    rest_length_m[b] = chord.norm();
    rest_frame_i[b] = p.orientation[end_i[b]].conjugate() * frame;
    rest_frame_j[b] = p.orientation[end_j[b]].conjugate() * frame;
  }
}

void BeamStore::renumber_ends(const std::vector<std::size_t>& perm) {
  std::vector<std::int32_t> new_slot(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) new_slot[perm[k]] = static_cast<std::int32_t>(k);
  for (std::size_t b = 0; b < size(); ++b) {
    end_i[b] = new_slot[end_i[b]];
    end_j[b] = new_slot[end_j[b]];
  }
}

namespace {
template <class T>
void keep(std::vector<T>& a, const std::vector<std::size_t>& kept) {
  std::vector<T> out;
  out.reserve(kept.size());
  for (std::size_t k : kept) out.push_back(a[k]);
  a.swap(out);
}
}  // namespace

void BeamStore::select(const std::vector<std::size_t>& kept) {
  keep(end_i, kept);
  keep(end_j, kept);
  keep(rest_length_m, kept);
  keep(rest_frame_i, kept);
  keep(rest_frame_j, kept);
  keep(strain_threshold, kept);
  keep(rotation_threshold_rad, kept);
  keep(intact, kept);
}

std::size_t BeamStore::count_intact() const {
  std::size_t n = 0;
  for (auto f : intact) n += f;
  return n;
}

namespace {
/// Loads and raw deformation measures shared by both evaluation paths.
struct BeamState {
  BeamLoad load;
  double strain;
  double sin2_i, cos_i, sin2_j, cos_j;  ///< |n x a_k|^2 and n . a_k
  double phi;
  double bend_energy_form;  ///< c_s(|b_i|^2+|b_j|^2) + c_c b_i.b_j
};

inline BeamState beam_state(const BeamLaw& law, const Vec3& x_i, const Vec3& x_j,
                            const Quat& frame_i, const Quat& frame_j, double rest_length) {
  const Vec3 r = x_j - x_i;
  const double length = r.norm();
  const double inv_length = 1.0 / length;
  const Vec3 n = r * inv_length;
  const Vec3 a_i = rotated_x_axis(frame_i);
  const Vec3 a_j = rotated_x_axis(frame_j);
  const Vec3 b_i = n.cross(a_i);  // rotation of end i relative to the chord (small angle)
  const Vec3 b_j = n.cross(a_j);

  const double inv_l0 = 1.0 / rest_length;
  const double k_axial = law.youngs_modulus_Pa * law.section.area_m2() * inv_l0;          // EA/L (P2)
  const double k_torsion = law.shear_modulus_Pa * law.section.polar_moment_m4() * inv_l0;  // GJ/L (P4)
  const double k_bend = law.youngs_modulus_Pa * law.section.second_moment_m4() * inv_l0;   // EI/L (P3)
  const double c_s = law.bending_c_self(), c_c = law.bending_c_cross();

  // Bending: B_k = dU/db_k; dU/dn and dU/drot_k follow from db_k = dn x a_k + n x (drot_k x a_k).
  const Vec3 B_i = k_bend * (2.0 * c_s * b_i + c_c * b_j);
  const Vec3 B_j = k_bend * (2.0 * c_s * b_j + c_c * b_i);
  Vec3 dU_dn = a_i.cross(B_i) + a_j.cross(B_j);
  Vec3 dU_drot_i = a_i.cross(B_i.cross(n));
  Vec3 dU_drot_j = a_j.cross(B_j.cross(n));

  // Torsion (P4): phi = 2 s n.vec(P), P = Q_j Q_i^*, s the sign of P's scalar part.
  const Quat P = frame_j * frame_i.conjugate();
  const double s = P.w() >= 0.0 ? 1.0 : -1.0;
  const Vec3 v = P.vec();
  const double phi = 2.0 * s * n.dot(v);
  const double torque_mag = k_torsion * phi;
  dU_dn += (2.0 * s * torque_mag) * v;
  const Vec3 v_cross_n = v.cross(n);
  dU_drot_i += (s * torque_mag) * (v_cross_n - P.w() * n);
  dU_drot_j += (s * torque_mag) * (v_cross_n + P.w() * n);

  // Axial (P2) plus the transverse part of dU/dn: dn/dx_j = (I - n n^T)/L.
  const double stretch = length - rest_length;
  const Vec3 dU_dxj = (k_axial * stretch) * n + (dU_dn - n.dot(dU_dn) * n) * inv_length;

  BeamState out;
  out.load.force_on_j_N = -dU_dxj;
  out.load.torque_on_i_N_m = -dU_drot_i;
  out.load.torque_on_j_N_m = -dU_drot_j;
  out.strain = stretch * inv_l0;
  out.sin2_i = b_i.squaredNorm();
  out.cos_i = n.dot(a_i);
  out.sin2_j = b_j.squaredNorm();
  out.cos_j = n.dot(a_j);
  out.phi = phi;
  out.bend_energy_form = c_s * (b_i.squaredNorm() + b_j.squaredNorm()) + c_c * b_i.dot(b_j);
  return out;
}
}  // namespace

BeamLaw::Result BeamLaw::evaluate(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                  const Quat& frame_j, double rest_length) const {
  const BeamState st = beam_state(*this, x_i, x_j, frame_i, frame_j, rest_length);
  const double inv_l0 = 1.0 / rest_length;
  const double stretch = st.strain * rest_length;
  Result out;
  out.load = st.load;
  out.deformation.strain = st.strain;
  out.deformation.angle_i_rad = std::atan2(std::sqrt(st.sin2_i), st.cos_i);
  out.deformation.angle_j_rad = std::atan2(std::sqrt(st.sin2_j), st.cos_j);
  out.deformation.twist_rad = st.phi;
  out.energy_J = 0.5 * youngs_modulus_Pa * section.area_m2() * inv_l0 * stretch * stretch +
                 0.5 * shear_modulus_Pa * section.polar_moment_m4() * inv_l0 * st.phi * st.phi +
                 youngs_modulus_Pa * section.second_moment_m4() * inv_l0 * st.bend_energy_form;
  return out;
}

BeamLaw::StepResult BeamLaw::evaluate_step(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                           const Quat& frame_j, double rest_length, double eps_th,
                                           double theta_th) const {
  const BeamState st = beam_state(*this, x_i, x_j, frame_i, frame_j, rest_length);
  const double stretch = st.strain > 0.0 ? st.strain / eps_th : 0.0;
  const double room = 1.0 - stretch * stretch;  // (P5): breaks when max(theta) >= theta_th * room
  bool breaks = room <= 0.0;
  if (!breaks) {
    const double limit = theta_th * room;
    // theta <= tan(theta) = sin/cos for cos > 0: if both bounds stay below the limit, no atan2.
    const double limit2 = limit * limit;
    const bool surely_intact = st.cos_i > 0.0 && st.cos_j > 0.0 &&
                               st.sin2_i < limit2 * st.cos_i * st.cos_i &&
                               st.sin2_j < limit2 * st.cos_j * st.cos_j;
    if (!surely_intact) {
      BeamDeformation d{st.strain, std::atan2(std::sqrt(st.sin2_i), st.cos_i),
                        std::atan2(std::sqrt(st.sin2_j), st.cos_j), st.phi};
      breaks = breaking_measure(d, eps_th, theta_th) >= 1.0;
    }
  }
  return {st.load, breaks};
}
}  // namespace fragsim
