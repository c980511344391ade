// First diffuse damage (SPEC §5.3): the centroid of the first breaks, on synthetic break
// events with a known answer: its height above the plate and offset from the load axis in units
// of D, and the time after first contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "fragsim/analysis/first_damage.hpp"
#include "fragsim/engine/weibull.hpp"

using namespace fragsim;
using namespace fragsim::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

/// A sphere of diameter D on the plate (z = 0) about the axis x = cx, y = cy: spheres on a ring
/// (centre of mass on the axis), then break events added by hand.
struct Impact {
  double D = 0.02, cx = 3e-3, cy = -1e-3, plate_z = 0.0, first_contact = 2e-6;
  std::vector<double> mass, time;
  std::vector<Vec3> initial, midpoint;
  Impact() {
    for (int k = 0; k < 6; ++k) {
      const double a = 2.0 * kPi * k / 6;
      mass.push_back(1e-6);
      initial.emplace_back(cx + 0.4 * D * std::cos(a), cy + 0.4 * D * std::sin(a), 0.5 * D);
    }
  }
  void add(double dx_D, double dy_D, double h_D, double t) {
    midpoint.emplace_back(cx + dx_D * D, cy + dy_D * D, plate_z + h_D * D);
    time.push_back(t);
  }
  [[nodiscard]] FirstDamageInput input() const {
    return {{mass, initial, time, midpoint, first_contact, plate_z}, D};
  }
};

}  // namespace

TEST(FirstDamage, CentroidOfTheFirstOnePercent) {
  Impact s;
  Rng rng(7);
  // 990 later breaks anywhere, listed first; then the 10 first (by time, 3-4 us, out of order):
  // a cross about (0.1 D, 0, 0.3 D), whose centroid is exactly there
  for (int j = 0; j < 990; ++j)
    s.add(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform(), 5e-6 + 1e-5 * rng.uniform());
  const double off[10][3] = {{0.02, 0, 0},  {-0.02, 0, 0}, {0, 0.03, 0},   {0, -0.03, 0},   {0, 0, 0.01},
                             {0, 0, -0.01}, {0.01, 0.01, 0}, {-0.01, -0.01, 0}, {0, 0.01, 0.02}, {0, -0.01, -0.02}};
  const double t_first[10] = {3.5e-6, 3.1e-6, 3.9e-6, 3.0e-6, 3.3e-6, 3.7e-6, 3.2e-6, 4.0e-6, 3.6e-6, 3.4e-6};
  for (int j = 0; j < 10; ++j) s.add(0.1 + off[j][0], off[j][1], 0.3 + off[j][2], t_first[j]);
  const FirstDamage d = locate_first_damage(s.input(), FirstDamageConfig{0.01, 5});
  ASSERT_EQ(d.status, FirstDamageStatus::ok);
  EXPECT_EQ(d.n_breaks, 1000);
  ASSERT_EQ(d.first_break.size(), 10u);
  for (std::int64_t r : d.first_break) EXPECT_GE(r, 990);  // exactly the ten first
  EXPECT_TRUE(std::is_sorted(d.first_break.begin(), d.first_break.end(),
                             [&](std::int64_t i, std::int64_t j) { return s.time[i] < s.time[j]; }));
  EXPECT_NEAR(d.axis_x_m, s.cx, 1e-15);
  EXPECT_NEAR(d.axis_y_m, s.cy, 1e-15);
  EXPECT_NEAR(d.height_diameters, 0.3, 1e-12);
  EXPECT_NEAR(d.height_m, 0.3 * s.D, 1e-14);
  EXPECT_NEAR(d.radial_offset_diameters, 0.1, 1e-12);
  EXPECT_NEAR(d.time_s, 4.0e-6, 1e-18);                      // the tenth break completes them
  EXPECT_NEAR(d.time_after_contact_s, 2.0e-6, 1e-18);        // after first contact at 2 us
  EXPECT_NEAR(d.mean_time_after_contact_s, 3.47e-6 - 2e-6, 1e-15);
  EXPECT_GT(d.radial_spread_diameters, d.radial_offset_diameters);
}

TEST(FirstDamage, ARingAboutTheAxisHasNoOffsetButItsRadiusAsSpread) {
  Impact s;
  for (int j = 0; j < 12; ++j)
    s.add(0.2 * std::cos(2.0 * kPi * j / 12), 0.2 * std::sin(2.0 * kPi * j / 12), 0.05, 1e-6 * (j + 3));
  for (int j = 0; j < 100; ++j) s.add(0.3, 0.0, 0.6, 1e-4);
  const FirstDamage d = locate_first_damage(s.input(), FirstDamageConfig{0.1, 1});  // ceil(11.2) = 12
  ASSERT_EQ(d.first_break.size(), 12u);
  EXPECT_NEAR(d.radial_offset_diameters, 0.0, 1e-12);
  EXPECT_NEAR(d.radial_spread_diameters, 0.2, 1e-12);
  EXPECT_NEAR(d.height_diameters, 0.05, 1e-12);
  EXPECT_NEAR(d.time_after_contact_s, 14e-6 - 2e-6, 1e-18);
}

TEST(FirstDamage, AtLeastMinBreaksAndTooFewIsUndefined) {
  Impact s;
  for (int j = 0; j < 100; ++j) s.add(0.0, 0.0, 0.01 * j, 1e-6 * j);
  // 1 % of 100 is 1 break: min_breaks 5 takes the first five (heights 0 .. 0.04 D)
  FirstDamage d = locate_first_damage(s.input(), FirstDamageConfig{0.01, 5});
  ASSERT_EQ(d.first_break.size(), 5u);
  EXPECT_NEAR(d.height_diameters, 0.02, 1e-12);
  EXPECT_NEAR(d.time_s, 4e-6, 1e-18);
  // never touched: no time after first contact
  s.first_contact = -1.0;
  d = locate_first_damage(s.input(), FirstDamageConfig{0.01, 5});
  EXPECT_EQ(d.time_after_contact_s, -1.0);
  // fewer breaks than min_breaks: not located
  Impact few;
  for (int j = 0; j < 3; ++j) few.add(0.0, 0.0, 0.1, 1e-6);
  const FirstDamage none = locate_first_damage(few.input(), FirstDamageConfig{0.01, 5});
  EXPECT_EQ(none.status, FirstDamageStatus::too_few_breaks);
  EXPECT_TRUE(none.first_break.empty());
  EXPECT_EQ(none.n_breaks, 3);
  // bad settings
  EXPECT_THROW((void)locate_first_damage(s.input(), FirstDamageConfig{0.0, 5}), std::invalid_argument);
  EXPECT_THROW((void)locate_first_damage(s.input(), FirstDamageConfig{1.5, 5}), std::invalid_argument);
  EXPECT_THROW((void)locate_first_damage(s.input(), FirstDamageConfig{0.01, 0}), std::invalid_argument);
  FirstDamageInput no_d = s.input();
  no_d.diameter_m = 0.0;
  EXPECT_THROW((void)locate_first_damage(no_d, FirstDamageConfig{}), std::invalid_argument);
}
