#include "fragsim/engine/beams.hpp"

#include <cmath>
#include <stdexcept>

#include "fragsim/util/gather.hpp"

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

void BeamStore::select(const std::vector<std::size_t>& kept) {
  gather(end_i, kept);
  gather(end_j, kept);
  gather(rest_length_m, kept);
  gather(rest_frame_i, kept);
  gather(rest_frame_j, kept);
  gather(strain_threshold, kept);
  gather(rotation_threshold_rad, kept);
  gather(intact, kept);
}

std::size_t BeamStore::count_intact() const {
  std::size_t n = 0;
  for (auto f : intact) n += f;
  return n;
}

namespace {
/// Loads and raw deformation measures shared by both evaluation paths: one lane of beam_lanes.hpp.
struct BeamState {
  BeamLoad load;
  double strain;
  double sin2_i, cos_i, sin2_j, cos_j;  ///< |n x a_k|^2 and n . a_k
  double phi;
  double bend_energy_form;  ///< c_s(|b_i|^2+|b_j|^2) + c_c b_i.b_j
  Vec3 nonconservative_force_on_j;
};

BeamState beam_state(const BeamLaw& law, const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                     const Quat& frame_j, double rest_length) {
  BeamLanes<1> L;
  for (int d = 0; d < 3; ++d) {
    L.xi[d][0] = x_i[d];
    L.xj[d][0] = x_j[d];
  }
  put_quat(frame_i, L.frame_i, 0);
  put_quat(frame_j, L.frame_j, 0);
  L.rest_length[0] = rest_length;
  evaluate_lanes(law.constants(), L);
  BeamState out;
  out.load.force_on_j_N = Vec3(L.force_on_j[0][0], L.force_on_j[1][0], L.force_on_j[2][0]);
  out.load.torque_on_i_N_m = Vec3(L.torque_i[0][0], L.torque_i[1][0], L.torque_i[2][0]);
  out.load.torque_on_j_N_m = Vec3(L.torque_j[0][0], L.torque_j[1][0], L.torque_j[2][0]);
  out.strain = L.strain[0];
  out.sin2_i = L.sin2_i[0];
  out.cos_i = L.cos_i[0];
  out.sin2_j = L.sin2_j[0];
  out.cos_j = L.cos_j[0];
  out.phi = L.phi[0];
  out.bend_energy_form = L.bend_form[0];
  out.nonconservative_force_on_j = Vec3(L.nonconservative_force_on_j[0][0], L.nonconservative_force_on_j[1][0],
                                        L.nonconservative_force_on_j[2][0]);
  return out;
}
}  // namespace

// Runtime dispatch (GCC ifunc): AVX2 where the CPU has it, the x86-64 baseline (SSE2) elsewhere.
// Neither contracts to FMA (-ffp-contract=off; "avx2" does not enable FMA), so both round alike.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void evaluate_batch(const BeamConstants& c, BeamBatch& batch) {
#pragma omp simd
  for (int l = 0; l < kBeamBatch; ++l) {
    quat_product(batch.orientation_i[0][l], batch.orientation_i[1][l], batch.orientation_i[2][l],
                 batch.orientation_i[3][l], batch.rest_frame_i[0][l], batch.rest_frame_i[1][l],
                 batch.rest_frame_i[2][l], batch.rest_frame_i[3][l], batch.frame_i[0][l],
                 batch.frame_i[1][l], batch.frame_i[2][l], batch.frame_i[3][l]);
    quat_product(batch.orientation_j[0][l], batch.orientation_j[1][l], batch.orientation_j[2][l],
                 batch.orientation_j[3][l], batch.rest_frame_j[0][l], batch.rest_frame_j[1][l],
                 batch.rest_frame_j[2][l], batch.rest_frame_j[3][l], batch.frame_j[0][l],
                 batch.frame_j[1][l], batch.frame_j[2][l], batch.frame_j[3][l]);
  }
  evaluate_lanes<kBeamBatch>(c, batch);
#pragma omp simd
  for (int l = 0; l < kBeamBatch; ++l)
    batch.verdict[l] = breaking_verdict_code(batch.strain[l], batch.sin2_i[l], batch.cos_i[l], batch.sin2_j[l],
                                        batch.cos_j[l], batch.strain_threshold[l],
                                        batch.rotation_threshold_rad[l], c.compression_breaks);
}

BeamLaw::Result BeamLaw::evaluate(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                  const Quat& frame_j, double rest_length) const {
  const BeamState st = beam_state(*this, x_i, x_j, frame_i, frame_j, rest_length);
  const double inv_l0 = 1.0 / rest_length;
  const double stretch = st.strain * rest_length;
  Result out;
  out.load = st.load;
  out.nonconservative_force_on_j_N = st.nonconservative_force_on_j;
  out.deformation.strain = st.strain;
  out.deformation.angle_i_rad = std::atan2(std::sqrt(st.sin2_i), st.cos_i);
  out.deformation.angle_j_rad = std::atan2(std::sqrt(st.sin2_j), st.cos_j);
  out.deformation.twist_rad = st.phi;
  const BeamConstants c = constants();
  out.energy_J = 0.5 * c.EA_N * inv_l0 * stretch * stretch + 0.5 * c.GJ_N_m2 * inv_l0 * st.phi * st.phi +
                 c.EI_N_m2 * inv_l0 * st.bend_energy_form;
  return out;
}

BeamLaw::StepResult BeamLaw::evaluate_step(const Vec3& x_i, const Vec3& x_j, const Quat& frame_i,
                                           const Quat& frame_j, double rest_length, double eps_th,
                                           double theta_th) const {
  const BeamState st = beam_state(*this, x_i, x_j, frame_i, frame_j, rest_length);
  const BeamVerdict verdict =
      breaking_verdict(st.strain, st.sin2_i, st.cos_i, st.sin2_j, st.cos_j, eps_th, theta_th,
                       compression_breaks ? 1.0 : 0.0);
  const bool breaks = verdict == verdict_breaks ||
                      (verdict == verdict_check_angles &&
                       breaks_at_angles(st.strain, st.sin2_i, st.cos_i, st.sin2_j, st.cos_j, eps_th, theta_th,
                                        compression_breaks));
  return {st.load, breaks};
}
}  // namespace fragsim
