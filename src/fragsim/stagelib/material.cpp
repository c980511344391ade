#include "fragsim/stagelib/material.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

namespace fragsim::stagelib {

using io::Range;

namespace {
/// Any modulus: > 0 and at most 1e13 Pa, ten times diamond's (1.2e12): beyond it a beam's or a
/// contact's frequency overflows the step estimate.
const Range kModulusRange{0.0, 1e13, false, true};
}  // namespace

HertzContactLaw Material::sphere_contact() const {
  return HertzContactLaw{particle_hertz_modulus_Pa / (1.0 - particle_poisson_ratio * particle_poisson_ratio),
                         damping_normal, damping_tangential, friction_coefficient, damping_law};
}

HertzContactLaw Material::plate_contact() const {
  return HertzContactLaw{effective_modulus(particle_hertz_modulus_Pa, particle_poisson_ratio,
                                           plate_modulus_Pa, plate_poisson_ratio),
                         damping_normal, 0.0, 0.0, damping_law};
}

std::string Material::damping_key(bool tangential) const {
  const bool viscous = damping_law == DampingLaw::viscous;
  return std::string("particles.contacts.") + (viscous ? "viscous_" : "tsuji_") + (tangential ? "tangential" : "normal") +
         (viscous ? "_1_s" : "");
}

void refuse_unstable_step(const UnstableTimeStep& e, const io::ParamReader& r, const Material& m,
                          const std::string& dt_key) {
  const FrequencyBound& b = e.bound();
  if (b.damping_ratio() > 0.75 && b.damping_source != DampingSource::drag)
    r.refuse(m.damping_key(b.damping_source == DampingSource::tangential_contact),
             "the contact damping is too strong for the time step: " + std::string(e.what()));
  r.refuse(dt_key, e.what());
}

void check_specimen_matches(const ParticleStore& p, const Material& m, const io::ParamReader& r,
                            const std::string& specimen_path) {
  double r_max = 0.0, worst_density = m.particle_density_kg_m3;
  for (std::size_t i = 0; i < p.size(); ++i) {
    r_max = std::max(r_max, p.radius_m[i]);
    const double rho = p.mass_kg[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(p.radius_m[i], 3));
    if (std::abs(rho - m.particle_density_kg_m3) > std::abs(worst_density - m.particle_density_kg_m3)) worst_density = rho;
  }
  const auto differs = [](double a, double b) { return !(std::abs(a - b) <= 1e-9 * std::abs(b)); };
  const auto refuse = [&](const char* key, const char* what, double value, const char* unit) {
    std::ostringstream msg;
    msg << "the specimen " << specimen_path << " was built with spheres of " << what << ' ' << value << ' ' << unit
        << " and the stage uses its spheres as they are; rebuild the specimen or restore the value";
    r.refuse(key, msg.str());
  };
  if (differs(worst_density, m.particle_density_kg_m3))
    refuse("particles.spheres.density_kg_m3", "density", worst_density, "kg/m^3");
  if (p.size() > 0 && differs(2.0 * r_max, m.particle_diameter_large_m))
    refuse("particles.spheres.diameter_large_m", "largest diameter", 2.0 * r_max, "m");
}

void read_beams(io::ParamReader& r, Material& m) {
  m.beam.youngs_modulus_Pa = r.require<double>("beams.elastic.youngs_modulus_Pa", kModulusRange);
  m.beam.shear_modulus_Pa = r.require<double>("beams.elastic.shear_modulus_Pa", kModulusRange);
  m.beam.section.diameter_m = r.require<double>("beams.elastic.diameter_m", Range::greater_than(0));
  m.beam.variant = r.choice<BendingVariant>(
      "beams.elastic.bending_variant",
      {{"euler_bernoulli", BendingVariant::euler_bernoulli},
       {"printed", BendingVariant::printed},
       {"study_literal", BendingVariant::study_literal}});
  m.beam.compression_breaks =
      r.choice<bool>("beams.thresholds.strain_term", {{"squared", true}, {"stretching", false}});
  const double k = r.require<double>("beams.thresholds.weibull_shape", Range::at_least(kMinWeibullShape));
  m.strain_threshold = {r.require<double>("beams.thresholds.strain_scale", Range::greater_than(0)), k};
  m.rotation_threshold_rad = {
      r.require<double>("beams.thresholds.rotation_scale_deg", Range::open(0, 180)) * std::numbers::pi / 180.0, k};
}

void read_particles(io::ParamReader& r, Material& m) {
  m.particle_diameter_large_m = r.require<double>("particles.spheres.diameter_large_m", Range::greater_than(0));
  m.particle_diameter_ratio = r.require<double>("particles.spheres.diameter_ratio", Range::closed(0.5, 1.0));
  m.particle_density_kg_m3 = r.require<double>("particles.spheres.density_kg_m3", Range{0.0, 1e5, false, true});  // osmium: 2.3e4
  m.particle_hertz_modulus_Pa = r.require<double>("particles.spheres.hertz_modulus_Pa", kModulusRange);
  m.particle_poisson_ratio = r.require<double>("particles.spheres.poisson_ratio", Range::half_open(0, 0.5));
  m.plate_modulus_Pa = r.require<double>("particles.plate.youngs_modulus_Pa", kModulusRange);
  m.plate_poisson_ratio = r.require<double>("particles.plate.poisson_ratio", Range::half_open(0, 0.5));
  // The damping law picks its coefficients, whose units differ: 1/s (viscous) or none (Tsuji).
  m.damping_law = r.choice<DampingLaw>("particles.contacts.damping_law",
                                       {{"viscous", DampingLaw::viscous}, {"tsuji", DampingLaw::tsuji}});
  const double viscous_n = r.require<double>("particles.contacts.viscous_normal_1_s", Range::at_least(0));
  const double viscous_t = r.require<double>("particles.contacts.viscous_tangential_1_s", Range::at_least(0));
  const double tsuji_n = r.require<double>("particles.contacts.tsuji_normal", Range::at_least(0));
  const double tsuji_t = r.require<double>("particles.contacts.tsuji_tangential", Range::at_least(0));
  const bool viscous = m.damping_law == DampingLaw::viscous;
  m.damping_normal = viscous ? viscous_n : tsuji_n;
  m.damping_tangential = viscous ? viscous_t : tsuji_t;
  m.contacts_between_bonded = r.require<bool>("particles.contacts.hertz_between_bonded");
  m.friction_coefficient = r.require<double>("particles.contacts.friction_coefficient", Range::at_least(0));
}

Material read_material(io::ParamReader& r) {
  Material m{};
  read_particles(r, m);
  read_beams(r, m);
  return m;
}

}  // namespace fragsim::stagelib
