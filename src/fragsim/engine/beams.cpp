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

std::size_t BeamStore::count_intact() const {
  std::size_t n = 0;
  for (auto f : intact) n += f;
  return n;
}

BeamLaw::Result BeamLaw::evaluate(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                  const Quat& frame_j, double rest_length) const {
  const Vec3 r = x_j - x_i;
  const double length = r.norm();
  const Vec3 n = r / length;
  const Vec3 a_i = rotated_x_axis(frame_i);
  const Vec3 a_j = rotated_x_axis(frame_j);
  const Vec3 b_i = n.cross(a_i);  // rotation of end i relative to the chord (small angle)
  const Vec3 b_j = n.cross(a_j);

  const double k_axial = youngs_modulus_Pa * section.area_m2() / rest_length;         // EA/L (P2)
  const double k_torsion = shear_modulus_Pa * section.polar_moment_m4() / rest_length;  // GJ/L (P4)
  const double k_bend = youngs_modulus_Pa * section.second_moment_m4() / rest_length;   // EI/L (P3)
  const double c_s = bending_c_self(), c_c = bending_c_cross();

  // Bending: dU/db_i, dU/db_j.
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
  const Vec3 dU_dxj = (k_axial * stretch) * n + (dU_dn - n.dot(dU_dn) * n) / length;

  Result out;
  out.load.force_on_j_N = -dU_dxj;
  out.load.torque_on_i_N_m = -dU_drot_i;
  out.load.torque_on_j_N_m = -dU_drot_j;
  out.deformation.strain = stretch / rest_length;
  out.deformation.angle_i_rad = std::atan2(b_i.norm(), n.dot(a_i));
  out.deformation.angle_j_rad = std::atan2(b_j.norm(), n.dot(a_j));
  out.deformation.twist_rad = phi;
  out.energy_J = 0.5 * k_axial * stretch * stretch + 0.5 * k_torsion * phi * phi +
                 k_bend * (c_s * (b_i.squaredNorm() + b_j.squaredNorm()) + c_c * b_i.dot(b_j));
  return out;
}

}  // namespace fragsim
