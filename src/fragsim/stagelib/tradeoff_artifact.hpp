// Schema "fragsim.tradeoff" (kTradeoffVersion): the speed-accuracy map, written by `tradeoff` from the
// impacts (and their fragments) that pipeline/tradeoff.mk runs with one knob changed each; and the
// reading of those runs and of their cost records. Layout in docs/artifacts.md, whose tables
// fragsim-schema generates from the schema function in tradeoff_artifact.cpp. Plain structs: the
// artifact code does not depend on the analysis library.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/schema.hpp"
#include "fragsim/stagelib/fragments_artifact.hpp"
#include "fragsim/stagelib/impact_artifacts.hpp"
#include "fragsim/stagelib/survey_artifact.hpp"

namespace fragsim::stagelib {

inline constexpr const char* kTradeoffSchema = "fragsim.tradeoff";
inline constexpr std::int64_t kTradeoffVersion = 2;  // 2: /tensile (the calibration's knobs), /scan (v_th, tau), /resolution

/// What the run that wrote an artifact cost (`<artifact>.cost`, written by run_stage). A run that
/// resumed from a checkpoint recorded its last segment only: its figures are scaled to the whole
/// run by steps.
struct RunCost {
  double wall_s = 0.0, cpu_s = 0.0;
  /// The share of the run's phase times (phase_*_s) spent stepping the physics (neighbours,
  /// beams, contacts, integration), not recording or checkpointing; 1 without phase times.
  double physics_fraction = 1.0;
};
RunCost read_run_cost(const std::filesystem::path& artifact, std::int64_t total_steps);

/// One impact of the elastic scene (breaking off), as the map reads it.
struct ElasticRunRecord {
  ImpactAttributes attributes;  ///< the impact's settings and summary
  std::vector<double> time_s, plate_force_N, center_of_mass_z_m, elastic_J;  ///< elastic: beams + contacts
  RunCost cost;
};
/// Refuses an impact with broken beams (not the elastic scene) or without a measured contact time.
ElasticRunRecord read_elastic_run(const io::ArtifactReader& impact);

/// One realization of the breaking impact: its fragments artifact and the impact it labels.
struct EnsembleRunRecord {
  double speed_m_s = 0.0, dt_s = 0.0, end_time_s = 0.0;
  double largest = 0.0, broken_fraction = 0.0, fragments = 0.0, dissipated_fraction = 0.0;
  std::vector<double> mass_fractions;
  std::int64_t particles = 0;
  RunCost cost;
};
/// From the fragments artifact's record (read_fragments) and the impact it labels.
EnsembleRunRecord ensemble_run(const FragmentsRecord& fragments, const io::ArtifactReader& impact);

/// One tensile test of the survey stage: its one rate (the row, not the curves) and its cost.
struct TensileRunRecord : SurveyRate {
  RunCost cost;
};
/// Refuses a survey artifact of more than one rate (the map runs one per knob value).
TensileRunRecord read_tensile_run(const io::ArtifactReader& survey);

struct ElasticRowRecord {
  std::int64_t integrator = 0;  ///< 0 Verlet, 1 Gear PC6
  double dt_fraction = 0.0, dt_s = 0.0, simulated_s = 0.0;
  double cpu_s = 0.0, wall_s = 0.0;  ///< the run's, times its physics_fraction (the recording left out)
  double force_rms = 0.0, com_max_D = 0.0, contact_time = 0.0, peak_elastic = 0.0, energy_balance = 0.0;
  bool pareto = false;  ///< on the Pareto front of (CPU s per simulated us, force error), resolved rows only
};

struct MeanSeRecord {
  double mean = 0.0, se = 0.0;
};

struct EnsembleRowRecord {
  std::int64_t knob = 0;  ///< index into TradeoffRecord::knob_names
  double value = 0.0;     ///< the knob's value (the reference: its dt as a fraction of the critical step)
  std::int64_t realizations = 0;
  double cpu_s_per_impact = 0.0, wall_s_per_impact = 0.0, cpu_s_per_simulated_us = 0.0;
  MeanSeRecord largest, broken_fraction, fragments, dissipated_fraction;
  double z_largest = 0.0, z_broken_fraction = 0.0, z_fragments = 0.0, z_dissipated_fraction = 0.0;
  double histogram_distance = 0.0, max_abs_z = 0.0;
};

struct RealizationRowRecord {
  std::int64_t realizations = 0;
  double cpu_s = 0.0;  ///< of that many reference impacts
  MeanSeRecord largest, broken_fraction, fragments, dissipated_fraction;
};

/// A tensile test with one knob changed (0 strain rate, 1 mass scale), against the reference test.
struct TensileRowRecord {
  std::int64_t knob = 0;
  double value = 0.0;
  TensileRunRecord run;
  /// |x - x_ref| / x_ref for E, strength and failure strain; |nu - nu_ref| for nu.
  double youngs_modulus_error = 0.0, poisson_ratio_error = 0.0, strength_error = 0.0, failure_strain_error = 0.0;
};

/// One speed of the scan analysed with its first `realizations` realizations.
struct ScanSpeedRecord {
  std::int64_t realizations = 0;
  double speed_m_s = 0.0;
  MeanSeRecord largest;
  std::string tau_status;       ///< the binned power law's (fit stage's "power_law")
  double tau = 0.0, tau_boot_se = 0.0;  ///< boot_se 0: not bootstrapped
};

/// The scan analysed with its first `realizations` realizations per speed.
struct ScanRowRecord {
  std::int64_t realizations = 0;
  double cpu_s = 0.0;  ///< of those impacts (every speed)
  std::string vth_status;
  double vth_m_s = 0.0, vth_boot_lo_m_s = 0.0, vth_boot_hi_m_s = 0.0, vth_boot_se_m_s = 0.0;
};

/// Realizations per speed that a standard error `target` needs, from the largest subset's:
/// ceil(n (se_n / target)^2).
struct RealizationsNeededRecord {
  std::string quantity;  ///< "v_th_m_s", or "tau@<speed>"
  double target = 0.0;
  std::int64_t realizations = 0;
};

/// One resolution (elements across the sphere at fixed D and material): its own calibration (the
/// micro parameters recalibrated), the tensile test with the study's micro parameters (held fixed),
/// and the reference ensemble on its specimens, against the scale's own resolution (row 0).
struct ResolutionRowRecord {
  double elements_across = 0.0;
  std::int64_t particles = 0, realizations = 0;  ///< the sphere's spheres; the ensemble's impacts
  double cpu_s_per_impact = 0.0;
  double calibration_cpu_s = 0.0;
  /// recalibrated: the calibration's beam modulus E_b, beam diameter d, threshold scales, and its
  /// macroscopic E, nu, strength, failure strain
  double beam_youngs_modulus_Pa = 0.0, beam_diameter_m = 0.0, strain_threshold_scale = 0.0, rotation_threshold_scale_rad = 0.0;
  double calibrated_youngs_modulus_Pa = 0.0, calibrated_poisson_ratio = 0.0, calibrated_strength_Pa = 0.0,
         calibrated_failure_strain = 0.0;
  TensileRunRecord fixed_micro;  ///< held fixed: the tensile test with the study's micro parameters
  MeanSeRecord largest, broken_fraction, fragments, dissipated_fraction;
  double z_largest = 0.0, z_broken_fraction = 0.0, z_dissipated_fraction = 0.0;  ///< against row 0
};

struct TradeoffRecord {
  double elastic_speed_m_s = 0.0, ensemble_speed_m_s = 0.0;
  std::vector<ElasticRowRecord> elastic;
  double reference_dt_s = 0.0, reference_cpu_s = 0.0;  ///< the finer reference run
  double floor_force_rms = 0.0, floor_com_max_D = 0.0, floor_contact_time = 0.0, floor_peak_elastic = 0.0;
  std::vector<std::string> knob_names;  ///< [0] is "reference"
  std::vector<EnsembleRowRecord> ensemble;
  std::vector<RealizationRowRecord> realizations;
  double significance = 0.0;
  int bins_per_decade = 0;
  double histogram_m_min = 0.0;
  /// Realizations the mean m_1 needs for a standard error of 0.01 and 0.02 (the reference's spread).
  std::int64_t largest_realizations_se_001 = 0, largest_realizations_se_002 = 0;
  TensileRunRecord tensile_reference;
  double tensile_reference_mass_scale = 1.0;
  std::vector<TensileRowRecord> tensile;
  std::vector<ScanRowRecord> scan;
  std::vector<ScanSpeedRecord> scan_speeds;
  std::vector<RealizationsNeededRecord> realizations_needed;
  double scan_tau_speed_m_s = 0.0;  ///< where tau's standard error is quoted (0: bootstrapped nowhere)
  std::vector<ResolutionRowRecord> resolution;  ///< [0]: the scale's own resolution
};

void write_tradeoff(const std::filesystem::path& target, const TradeoffRecord& t, io::Provenance provenance);
/// The fields of fragsim.tradeoff, for fragsim-schema.
std::vector<io::schema::Field> tradeoff_fields();

}  // namespace fragsim::stagelib
