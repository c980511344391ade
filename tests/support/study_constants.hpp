// The study's parameters (SPEC §3, its Table 1), held once for the C++ tests. SI units; each name
// carries its unit (_Pa, _m, _kg_m3, _rad, _1_s, _s) or says it is dimensionless. The values are
// those of params/particles.toml and params/beams.toml; the tests restate them here rather than
// read the files, so that a changed parameter file does not silently move a unit test.
//
// A constant that a test chooses for itself (a lattice spacing, a speed, a tolerance, a Poisson
// ratio other than the study's) stays local to its test file.
#pragma once

#include <numbers>

namespace fragsim::test {

// Beams (SPEC §1.2 and §3; params/beams.toml [elastic])
inline constexpr double kBeamYoungsModulus_Pa = 6.0e9;  // E_b
inline constexpr double kBeamShearModulus_Pa = 6.0e9;   // G_b
inline constexpr double kBeamDiameter_m = 0.5e-3;       // d: A = pi d^2/4, I = pi d^4/64, J = pi d^4/32
inline constexpr double kBeamLength_m = 0.5e-3;         // L, the mean (rest) length of a beam

// Breaking thresholds (SPEC §1.3 (P5)-(P6) and §3; params/beams.toml [thresholds])
inline constexpr double kStrainScale = 0.02;                              // eps0 (dimensionless)
inline constexpr double kRotationScale_rad = 3.0 * std::numbers::pi / 180.0;  // theta0 = 3 deg
inline constexpr double kWeibullShapeStrong = 3.0;  // k, strong disorder (dimensionless)
inline constexpr double kWeibullShapeWeak = 10.0;   // k, weak disorder (dimensionless)

// Spheres (SPEC §1 and §3; params/particles.toml [spheres])
inline constexpr double kD1_m = 0.5e-3;                // D1, the large sphere's diameter
inline constexpr double kR1_m = 0.5 * kD1_m;           // D1 / 2 = 0.25 mm
inline constexpr double kDiameterRatio = 0.95;         // D2 / D1 (dimensionless)
inline constexpr double kDensity_kg_m3 = 3000.0;       // rho
inline constexpr double kParticleHertzModulus_Pa = 3.0e9;  // E_p of (P1)
inline constexpr double kParticlePoisson = 0.2;  // nu_p of (P1); not in Table 1, params/particles.toml

// Plate (SPEC §1.1 and §3; params/particles.toml [plate])
inline constexpr double kPlateModulus_Pa = 70.0e9;  // E_w
inline constexpr double kPlatePoisson = 0.2;        // nu_w; not in Table 1, params/particles.toml

// Contacts (SPEC §1.1 and §3; params/particles.toml [contacts], the printed viscous reading)
inline constexpr double kFriction = 1.0;                // mu (dimensionless)
inline constexpr double kViscousNormal_1_s = 0.25;      // gamma_n
inline constexpr double kViscousTangential_1_s = 0.05;  // gamma_t

}  // namespace fragsim::test
