#include "fragsim/stagelib/fit_artifact.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace fragsim::stagelib {

namespace {
using Doubles = std::span<const double>;
using Ints = std::span<const std::int64_t>;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) if (!item.empty()) out.push_back(item);
  return out;
}

void write_entry(io::ArtifactWriter& w, const std::string& g, const FitEntryRecord& e) {
  w.set_attribute(g, "status", e.status);
  w.set_attribute(g, "note", e.note);
  w.set_attribute(g, "range_lo", e.range_lo);
  w.set_attribute(g, "range_hi", e.range_hi);
  w.set_attribute(g, "range_split", e.range_split);
  w.set_attribute(g, "objective", e.objective);
  w.set_attribute(g, "n_points", e.n_points);
  w.set_attribute(g, "n_fragments", e.n_fragments);
  w.set_attribute(g, "dof", e.dof);
  w.set_attribute(g, "boot_valid", e.boot_valid);
  w.set_attribute(g, "boot_resamples", e.boot_resamples);
  std::vector<std::string> names;
  for (const auto& p : e.params) {
    names.push_back(p.name);
    w.set_attribute(g, p.name, p.value);
    w.set_attribute(g, p.name + "_se", p.se);
    w.set_attribute(g, p.name + "_bootstrapped", static_cast<std::int64_t>(p.bootstrapped));
    w.set_attribute(g, p.name + "_boot_se", p.boot_se);
    w.set_attribute(g, p.name + "_boot_lo", p.boot_lo);
    w.set_attribute(g, p.name + "_boot_hi", p.boot_hi);
  }
  w.set_attribute(g, "parameters", join(names));
}

FitEntryRecord read_entry(const io::ArtifactReader& r, const std::string& g) {
  FitEntryRecord e;
  e.status = r.string_attribute(g, "status");
  e.note = r.string_attribute(g, "note");
  e.range_lo = r.double_attribute(g, "range_lo");
  e.range_hi = r.double_attribute(g, "range_hi");
  e.range_split = r.double_attribute(g, "range_split");
  e.objective = r.double_attribute(g, "objective");
  e.n_points = r.int_attribute(g, "n_points");
  e.n_fragments = r.int_attribute(g, "n_fragments");
  e.dof = r.int_attribute(g, "dof");
  e.boot_valid = r.int_attribute(g, "boot_valid");
  e.boot_resamples = r.int_attribute(g, "boot_resamples");
  for (const std::string& name : split(r.string_attribute(g, "parameters"))) {
    FitParameterRecord p;
    p.name = name;
    p.value = r.double_attribute(g, name);
    p.se = r.double_attribute(g, name + "_se");
    p.bootstrapped = r.int_attribute(g, name + "_bootstrapped") != 0;
    p.boot_se = r.double_attribute(g, name + "_boot_se");
    p.boot_lo = r.double_attribute(g, name + "_boot_lo");
    p.boot_hi = r.double_attribute(g, name + "_boot_hi");
    e.params.push_back(p);
  }
  return e;
}

/// `folder`: "threshold" (v_th's two rules) or "threshold_definitions" (the study's).
void write_threshold(io::ArtifactWriter& w, const ThresholdRecord& t, const std::string& folder = "threshold") {
  const std::string g = folder + "/" + t.rule;
  w.set_attribute(g, "status", t.status);
  w.set_attribute(g, "speed_m_s", t.speed_m_s);
  w.set_attribute(g, "bootstrapped", static_cast<std::int64_t>(t.bootstrapped));
  w.set_attribute(g, "boot_lo_m_s", t.boot_lo);
  w.set_attribute(g, "boot_hi_m_s", t.boot_hi);
  w.set_attribute(g, "boot_se_m_s", t.boot_se);
  w.set_attribute(g, "boot_valid", t.boot_valid);
  w.set_attribute(g, "boot_resamples", t.boot_resamples);
}

ThresholdRecord read_threshold(const io::ArtifactReader& r, const std::string& rule,
                               const std::string& folder = "threshold") {
  const std::string g = folder + "/" + rule;
  ThresholdRecord t;
  t.rule = rule;
  t.status = r.string_attribute(g, "status");
  t.speed_m_s = r.double_attribute(g, "speed_m_s");
  t.bootstrapped = r.int_attribute(g, "bootstrapped") != 0;
  t.boot_lo = r.double_attribute(g, "boot_lo_m_s");
  t.boot_hi = r.double_attribute(g, "boot_hi_m_s");
  t.boot_se = r.double_attribute(g, "boot_se_m_s");
  t.boot_valid = r.int_attribute(g, "boot_valid");
  t.boot_resamples = r.int_attribute(g, "boot_resamples");
  return t;
}
}  // namespace

const FitParameterRecord* FitEntryRecord::param(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

std::string speed_key(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void write_fit(const std::filesystem::path& target, const FitRecord& f, io::Provenance provenance) {
  provenance.schema_name = kFitSchema;
  provenance.schema_version = kFitVersion;
  io::ArtifactWriter w(target, provenance);
  w.write("realizations/speed_m_s", Doubles(f.realization_speed_m_s), "m/s");
  w.write("realizations/realization_seed", Ints(f.realization_seed), "1");
  w.write("realizations/n_fragments", Ints(f.realization_n_fragments), "1");
  w.write("realizations/n_singletons", Ints(f.realization_n_singletons), "1");
  w.write("realizations/largest", Doubles(f.realization_largest), "1");
  w.write("realizations/second", Doubles(f.realization_second), "1");
  w.write("realizations/m2_over_m1", Doubles(f.realization_m2_over_m1), "1");
  w.write("realizations/n_cracks", Ints(f.realization_n_cracks), "1");
  w.write("realizations/crack_spacing_rad", Doubles(f.realization_crack_spacing_rad), "rad");
  w.write("regimes/speed_m_s", Doubles(f.speed_m_s), "m/s");
  w.write("regimes/n_realizations", Ints(f.n_realizations), "1");
  w.write("regimes/n_not_fragmented", Ints(f.n_not_fragmented), "1");
  w.write("regimes/n_below_level", Ints(f.n_below_level), "1");
  w.write("regimes/largest_mean", Doubles(f.largest_mean), "1");
  w.write("regimes/largest_se", Doubles(f.largest_se), "1");
  w.write("regimes/second_mean", Doubles(f.second_mean), "1");
  w.write("regimes/second_se", Doubles(f.second_se), "1");
  w.write("regimes/m2_over_m1_mean", Doubles(f.m2_over_m1_mean), "1");
  w.write("regimes/m2_over_m1_se", Doubles(f.m2_over_m1_se), "1");
  w.write("regimes/n_fragments_mean", Doubles(f.n_fragments_mean), "1");
  w.write("regimes/n_fragments_se", Doubles(f.n_fragments_se), "1");
  w.set_attribute("threshold", "rule", f.threshold.rule);
  write_threshold(w, f.threshold);
  write_threshold(w, f.threshold_other);
  for (const ThresholdRecord* t : {&f.onset, &f.second_peak, &f.m2m1_peak})
    write_threshold(w, *t, "threshold_definitions");
  w.set_attribute("threshold_definitions", "onset_level", f.onset_level);
  const CrackSpacingRecord& c = f.cracks;
  w.write("cracks/n_defined", Ints(c.n_defined), "1");
  w.write("cracks/spacing_mean_rad", Doubles(c.spacing_mean_rad), "rad");
  w.write("cracks/spacing_se_rad", Doubles(c.spacing_se_rad), "rad");
  w.write("cracks/n_cracks_mean", Doubles(c.cracks_mean), "1");
  w.write("cracks/n_cracks_se", Doubles(c.cracks_se), "1");
  write_cracks_settings(w, "cracks", c.params);
  w.write("distributions/mass_bin_edges", Doubles(f.bin_edges), "1");
  w.write("distributions/mass_bin_centre", Doubles(f.bin_centre), "1");
  if (f.distributions.size() != f.speed_m_s.size())
    throw std::invalid_argument("write_fit: one distribution per speed expected");
  for (const DistributionRecord& d : f.distributions) {
    const std::string g = "distributions/v" + speed_key(d.speed_m_s);
    w.write(g + "/counts", Ints(d.counts), "1");
    w.write(g + "/density", Doubles(d.density), "1");
    w.write(g + "/density_se", Doubles(d.density_se), "1");
    w.write(g + "/q3_size", Doubles(d.q3_size), "1");
    w.write(g + "/q3", Doubles(d.q3), "1");
    w.write(g + "/q3_mid", Doubles(d.q3_mid), "1");
    w.set_attribute(g, "speed_m_s", d.speed_m_s);
    w.set_attribute(g, "n_realizations", d.n_realizations);
    w.set_attribute(g, "n_fragments", d.n_fragments);
    for (const std::string& name : kFitNames) {
      const auto it = d.fits.find(name);
      if (it == d.fits.end()) throw std::invalid_argument("write_fit: no fit '" + name + "'");
      write_entry(w, g + "/" + name, it->second);
    }
  }
  w.set_attribute("/", "n_particles", f.n_particles);
  w.set_attribute("/", "n_impacts", f.n_impacts);
  w.set_attribute("/", "n_speeds", f.speed_m_s.size());
  w.set_attribute("/", "bins_per_decade", f.bins_per_decade);
  w.set_attribute("/", "bootstrap_resamples", f.bootstrap_resamples);
  w.set_attribute("/", "bootstrap_min_realizations", f.bootstrap_min_realizations);
  w.set_attribute("/", "confidence", f.confidence);
  w.set_attribute("/", "largest_level", f.largest_level);
  w.set_attribute("/", "range_min_particles", f.range_min_particles);
  w.set_attribute("/", "range_max_mass", f.range_max_mass);
  w.set_attribute("/", "combined_min_particles", f.combined_min_particles);
  w.set_attribute("/", "onset_level", f.onset_level);
  w.set_attribute("/", "q3_large_size_lo", f.q3_large_size_lo);
  w.set_attribute("/", "q3_large_size_hi", f.q3_large_size_hi);
  w.set_attribute("/", "two_part_split_mass", f.two_part_split_mass);
  w.set_attribute("/", "two_part_split_edge", f.two_part_split_edge);
  w.set_attribute("/", "two_part_min_particles", f.two_part_min_particles);
  w.set_attribute("/", "two_part_min_large_fragments", f.two_part_min_large_fragments);
  w.set_attribute("/", "two_part_speed_m_s", f.two_part_speed_m_s);
  w.commit();
}

FitRecord read_fit(const io::ArtifactReader& r) {
  FitRecord f;
  f.realization_speed_m_s = r.read<double>("realizations/speed_m_s", "m/s");
  const std::size_t ni = f.realization_speed_m_s.size();
  f.realization_seed = r.read<std::int64_t>("realizations/realization_seed", "1", ni);
  f.realization_n_fragments = r.read<std::int64_t>("realizations/n_fragments", "1", ni);
  f.realization_n_singletons = r.read<std::int64_t>("realizations/n_singletons", "1", ni);
  f.realization_largest = r.read<double>("realizations/largest", "1", ni);
  f.realization_second = r.read<double>("realizations/second", "1", ni);
  f.realization_m2_over_m1 = r.read<double>("realizations/m2_over_m1", "1", ni);
  f.realization_n_cracks = r.read<std::int64_t>("realizations/n_cracks", "1", ni);
  f.realization_crack_spacing_rad = r.read<double>("realizations/crack_spacing_rad", "rad", ni);
  f.speed_m_s = r.read<double>("regimes/speed_m_s", "m/s");
  const std::size_t nv = f.speed_m_s.size();
  f.n_realizations = r.read<std::int64_t>("regimes/n_realizations", "1", nv);
  f.n_not_fragmented = r.read<std::int64_t>("regimes/n_not_fragmented", "1", nv);
  f.n_below_level = r.read<std::int64_t>("regimes/n_below_level", "1", nv);
  f.largest_mean = r.read<double>("regimes/largest_mean", "1", nv);
  f.largest_se = r.read<double>("regimes/largest_se", "1", nv);
  f.second_mean = r.read<double>("regimes/second_mean", "1", nv);
  f.second_se = r.read<double>("regimes/second_se", "1", nv);
  f.m2_over_m1_mean = r.read<double>("regimes/m2_over_m1_mean", "1", nv);
  f.m2_over_m1_se = r.read<double>("regimes/m2_over_m1_se", "1", nv);
  f.n_fragments_mean = r.read<double>("regimes/n_fragments_mean", "1", nv);
  f.n_fragments_se = r.read<double>("regimes/n_fragments_se", "1", nv);
  CrackSpacingRecord& c = f.cracks;
  c.n_defined = r.read<std::int64_t>("cracks/n_defined", "1", nv);
  c.spacing_mean_rad = r.read<double>("cracks/spacing_mean_rad", "rad", nv);
  c.spacing_se_rad = r.read<double>("cracks/spacing_se_rad", "rad", nv);
  c.cracks_mean = r.read<double>("cracks/n_cracks_mean", "1", nv);
  c.cracks_se = r.read<double>("cracks/n_cracks_se", "1", nv);
  c.params = read_cracks_settings(r, "cracks");
  const std::string rule = r.string_attribute("threshold", "rule");
  f.threshold = read_threshold(r, rule);
  f.threshold_other = read_threshold(r, rule == "m2m1_peak" ? "largest_level" : "m2m1_peak");
  f.onset = read_threshold(r, "onset", "threshold_definitions");
  f.second_peak = read_threshold(r, "second_peak", "threshold_definitions");
  f.m2m1_peak = read_threshold(r, "m2m1_peak", "threshold_definitions");
  f.bin_edges = r.read<double>("distributions/mass_bin_edges", "1");
  const std::size_t nb = f.bin_edges.empty() ? 0 : f.bin_edges.size() - 1;
  f.bin_centre = r.read<double>("distributions/mass_bin_centre", "1", nb);
  for (double v : f.speed_m_s) {
    DistributionRecord d;
    const std::string g = "distributions/v" + speed_key(v);
    d.speed_m_s = r.double_attribute(g, "speed_m_s");
    d.n_realizations = r.int_attribute(g, "n_realizations");
    d.n_fragments = r.int_attribute(g, "n_fragments");
    d.counts = r.read<std::int64_t>(g + "/counts", "1", nb);
    d.density = r.read<double>(g + "/density", "1", nb);
    d.density_se = r.read<double>(g + "/density_se", "1", nb);
    d.q3_size = r.read<double>(g + "/q3_size", "1");
    d.q3 = r.read<double>(g + "/q3", "1", d.q3_size.size());
    d.q3_mid = r.read<double>(g + "/q3_mid", "1", d.q3_size.size());
    for (const std::string& name : kFitNames) d.fits[name] = read_entry(r, g + "/" + name);
    f.distributions.push_back(std::move(d));
  }
  f.n_particles = r.int_attribute("/", "n_particles");
  f.n_impacts = r.int_attribute("/", "n_impacts");
  f.bins_per_decade = r.int_attribute("/", "bins_per_decade");
  f.bootstrap_resamples = r.int_attribute("/", "bootstrap_resamples");
  f.bootstrap_min_realizations = r.int_attribute("/", "bootstrap_min_realizations");
  f.confidence = r.double_attribute("/", "confidence");
  f.largest_level = r.double_attribute("/", "largest_level");
  f.range_min_particles = r.double_attribute("/", "range_min_particles");
  f.range_max_mass = r.double_attribute("/", "range_max_mass");
  f.combined_min_particles = r.double_attribute("/", "combined_min_particles");
  f.onset_level = r.double_attribute("/", "onset_level");
  f.q3_large_size_lo = r.double_attribute("/", "q3_large_size_lo");
  f.q3_large_size_hi = r.double_attribute("/", "q3_large_size_hi");
  f.two_part_split_mass = r.double_attribute("/", "two_part_split_mass");
  f.two_part_split_edge = r.double_attribute("/", "two_part_split_edge");
  f.two_part_min_particles = r.double_attribute("/", "two_part_min_particles");
  f.two_part_min_large_fragments = r.int_attribute("/", "two_part_min_large_fragments");
  f.two_part_speed_m_s = r.double_attribute("/", "two_part_speed_m_s");
  return f;
}

// ---- LaTeX macros ----------------------------------------------------------------------------

namespace {

const char* kNa = "n/a";

/// Value and uncertainty in a common notation: the uncertainty to 2 significant digits and the
/// value to the same decimal place; without one, 4 significant digits. Outside [1e-3, 1e5)
/// both are scaled by a common power of ten, printed as \ensuremath{x\times10^{e}}.
struct Notation {
  int exponent = 0, decimals = 0;
};
Notation notation(double value, double se) {
  Notation n;
  const double a = std::abs(value);
  if (a != 0.0 && (a < 1e-3 || a >= 1e5)) n.exponent = static_cast<int>(std::floor(std::log10(a)));
  const double scale = std::pow(10.0, -n.exponent);
  if (se > 0.0 && std::isfinite(se)) {
    n.decimals = std::max(0, 1 - static_cast<int>(std::floor(std::log10(se * scale))));
  } else {
    const double v = a * scale;
    n.decimals = v == 0.0 ? 0 : std::max(0, 3 - static_cast<int>(std::floor(std::log10(v))));
  }
  n.decimals = std::min(n.decimals, 12);
  return n;
}
std::string digits(double x, const Notation& n) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", n.decimals, x * std::pow(10.0, -n.exponent));
  std::string s(buf);
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s.erase(0, s[0] == '-' ? 1 : 0);
  return s;
}
std::string in_notation(double x, const Notation& n) {
  const std::string d = digits(x, n);
  return n.exponent == 0 ? d : "\\ensuremath{" + d + "\\times10^{" + std::to_string(n.exponent) + "}}";
}
std::string plus_minus(double v, double se, const Notation& n) {
  const std::string body = digits(v, n) + " \\pm " + digits(se, n);
  return n.exponent == 0 ? "\\ensuremath{" + body + "}"
                         : "\\ensuremath{(" + body + ")\\times10^{" + std::to_string(n.exponent) + "}}";
}
std::string count(std::int64_t v) { return std::to_string(v); }
/// Text for LaTeX's text mode: underscores become spaces, other specials escaped.
std::string text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_') out += ' ';
    else if (c == '&' || c == '%' || c == '$' || c == '#' || c == '{' || c == '}') out += std::string("\\") + c;
    else if (c == '\\' || c == '^' || c == '~') out += ' ';
    else out += c;
  }
  return out;
}

/// Every name the file defines starts with `prefix` (letters only, may be empty).
class Macros {
 public:
  explicit Macros(std::string prefix) : prefix_(std::move(prefix)) {}
  void global(const std::string& name, const std::string& value) {
    out_ << "\\newcommand{\\" << prefix_ << name << "}{" << value << "}\n";
  }
  void value(const std::string& key, const std::string& where, const std::string& v) {
    out_ << "\\expandafter\\newcommand\\csname " << prefix_ << "fsv@" << key << "@" << where << "\\endcsname{"
         << (values_na_ ? kNa : v) << "}\n";
  }
  /// While set, every per-speed value is written as n/a (the keys of a speed that is not there).
  void values_na(bool on) { values_na_ = on; }
  void comment(const std::string& c) { out_ << "% " << c << "\n"; }
  void raw(const std::string& line) { out_ << line << "\n"; }
  [[nodiscard]] std::string str() const { return out_.str(); }

 private:
  std::string prefix_;
  std::ostringstream out_;
  bool values_na_ = false;
};

/// Per-speed macros of one speed (`where`: its key, or "near").
void speed_macros(Macros& m, const FitRecord& f, std::size_t k, const std::string& where) {
  const auto mean_se = [&](const std::string& key, double mean, double se, std::int64_t n) {
    const Notation nt = notation(mean, n >= 2 ? se : 0.0);
    m.value(key, where, in_notation(mean, nt));
    m.value(key + "Se", where, n >= 2 ? in_notation(se, nt) : kNa);
    m.value(key + "PM", where, n >= 2 ? plus_minus(mean, se, nt) : in_notation(mean, nt));
  };
  const std::int64_t n = f.n_realizations[k];
  m.value("speed", where, speed_key(f.speed_m_s[k]));
  m.value("realizations", where, count(n));
  m.value("notFragmented", where, count(f.n_not_fragmented[k]));
  m.value("belowLevel", where, count(f.n_below_level[k]));
  mean_se("largest", f.largest_mean[k], f.largest_se[k], n);
  mean_se("second", f.second_mean[k], f.second_se[k], n);
  mean_se("mm", f.m2_over_m1_mean[k], f.m2_over_m1_se[k], n);
  mean_se("nFragments", f.n_fragments_mean[k], f.n_fragments_se[k], n);
  // the meridional crack spacing (degrees) and count over the realizations where it is defined
  {
    const std::int64_t nd = f.cracks.n_defined[k];
    constexpr double deg = 180.0 / std::numbers::pi;
    m.value("crackDefined", where, count(nd));
    const auto crack = [&](const std::string& key, double mean, double se) {
      if (nd == 0) {
        for (const char* s : {"", "Se", "PM"}) m.value(key + s, where, kNa);
      } else {
        mean_se(key, mean, se, nd);
      }
    };
    crack("crackSpacing", deg * f.cracks.spacing_mean_rad[k], deg * f.cracks.spacing_se_rad[k]);
    crack("crackCount", f.cracks.cracks_mean[k], f.cracks.cracks_se[k]);
  }
  const DistributionRecord& d = f.distributions[k];
  m.value("fragments", where, count(d.n_fragments));
  const std::vector<std::pair<std::string, std::string>> fits{
      {"power_law", "pl"},       {"power_law_mle", "mle"},         {"q3_weibull", "qthree"},
      {"combined", "comb"},      {"q3_weibull_large", "qthreeLarge"}, {"two_part", "tp"}};
  const std::vector<std::pair<std::string, std::string>> params{
      {"tau", "Tau"}, {"amplitude", "Amplitude"}, {"s_c", "Sc"}, {"k_s", "Ks"},
      {"m_o", "Mo"},  {"m_l", "Ml"},              {"k_l", "Kl"}, {"weibull_weight", "WeibullWeight"}};
  for (const auto& [name, prefix] : fits) {
    const FitEntryRecord& e = d.fits.at(name);
    m.value(prefix + "Status", where, text(e.status));
    const Notation nr = notation(e.range_lo, 0.0), nh = notation(e.range_hi, 0.0);
    m.value(prefix + "RangeLo", where, e.range_hi > 0.0 ? in_notation(e.range_lo, nr) : kNa);
    m.value(prefix + "RangeHi", where, e.range_hi > 0.0 ? in_notation(e.range_hi, nh) : kNa);
    if (name == "two_part")
      m.value(prefix + "Split", where, e.range_split > 0.0 ? in_notation(e.range_split, notation(e.range_split, 0.0)) : kNa);
    m.value(prefix + "Points", where, count(e.n_points));
    m.value(prefix + "BootValid", where, count(e.boot_valid));
    for (const auto& [pname, pmac] : params) {
      const FitParameterRecord* p = e.param(pname);
      const bool q3 = name == "q3_weibull" || name == "q3_weibull_large";
      const bool belongs = (name == "power_law" && (pname == "tau" || pname == "amplitude")) ||
                           (name == "power_law_mle" && pname == "tau") ||
                           (q3 && (pname == "s_c" || pname == "k_s")) ||
                           ((name == "combined" || name == "two_part") && pname != "s_c" && pname != "k_s");
      if (!belongs) continue;
      const std::string key = prefix + pmac;
      if (!p) {
        for (const char* s : {"", "Se", "PM", "BootSe", "BootLo", "BootHi"}) m.value(key + s, where, kNa);
        continue;
      }
      const Notation nt = notation(p->value, p->se);
      m.value(key, where, in_notation(p->value, nt));
      m.value(key + "Se", where, in_notation(p->se, nt));
      m.value(key + "PM", where, plus_minus(p->value, p->se, nt));
      m.value(key + "BootSe", where, p->bootstrapped ? in_notation(p->boot_se, nt) : kNa);
      m.value(key + "BootLo", where, p->bootstrapped ? in_notation(p->boot_lo, nt) : kNa);
      m.value(key + "BootHi", where, p->bootstrapped ? in_notation(p->boot_hi, nt) : kNa);
    }
  }
}

void threshold_macros(Macros& m, const std::string& name, const ThresholdRecord& t, const std::string& rule) {
  const bool ok = t.status == "ok";
  const Notation nt = notation(t.speed_m_s, t.bootstrapped ? t.boot_se : 0.0);
  m.global(name + "Rule", rule);
  m.global(name + "Status", text(t.status));
  m.global(name, ok ? in_notation(t.speed_m_s, nt) : kNa);
  m.global(name + "Edge", t.status == "at_lower_edge" || t.status == "at_upper_edge" ? speed_key(t.speed_m_s) : kNa);
  m.global(name + "Low", ok && t.bootstrapped ? in_notation(t.boot_lo, nt) : kNa);
  m.global(name + "High", ok && t.bootstrapped ? in_notation(t.boot_hi, nt) : kNa);
  m.global(name + "Se", ok && t.bootstrapped ? in_notation(t.boot_se, nt) : kNa);
  m.global(name + "BootValid", count(t.boot_valid));
}

}  // namespace

bool valid_macro_prefix(const std::string& prefix) {
  return std::all_of(prefix.begin(), prefix.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); });
}

void write_results_macros(const std::filesystem::path& target, const FitRecord& f, const std::string& scale,
                          const std::string& prefix) {
  if (f.speed_m_s.empty()) throw std::invalid_argument("write_results_macros: no speeds");
  if (!valid_macro_prefix(prefix))
    throw std::invalid_argument("write_results_macros: macro prefix '" + prefix + "' is not letters only");
  if (f.cracks.n_defined.size() != f.speed_m_s.size())
    throw std::invalid_argument("write_results_macros: one crack spacing per speed expected");
  Macros g(prefix);
  const std::string fsv = prefix + "fsv";
  g.comment("fragsim results (written by the fit stage; do not edit). Names: docs/artifacts.md, results.tex.");
  g.comment("Per speed: \\" + fsv + "{key}{speed}, speed as in the file names (120, 92.5) or 'near' (nearest v_th).");
  if (!prefix.empty()) g.comment("Every name is prefixed with '" + prefix + "' (fit --macro-prefix).");
  g.raw("\\newcommand{\\" + fsv + "}[2]{\\ifcsname " + fsv + "@#1@#2\\endcsname\\csname " + fsv +
        "@#1@#2\\endcsname\\else\\textbf{??#1@#2}\\fi}");
  std::string speeds;
  std::int64_t rmin = f.n_realizations.front(), rmax = rmin;
  for (std::size_t k = 0; k < f.speed_m_s.size(); ++k) {
    speeds += (k ? ", " : "") + speed_key(f.speed_m_s[k]);
    rmin = std::min(rmin, f.n_realizations[k]);
    rmax = std::max(rmax, f.n_realizations[k]);
  }
  g.global("fsScale", text(scale));
  g.global("fsParticles", count(f.n_particles));
  g.global("fsImpacts", count(f.n_impacts));
  g.global("fsNSpeeds", count(static_cast<std::int64_t>(f.speed_m_s.size())));
  g.global("fsSpeeds", speeds);
  g.global("fsRealizations", rmin == rmax ? count(rmin) : count(rmin) + "--" + count(rmax));
  g.global("fsBootstrap", count(f.bootstrap_resamples));
  g.global("fsBootstrapMinRealizations", count(f.bootstrap_min_realizations));
  g.global("fsConfidence", speed_key(100.0 * f.confidence));
  g.global("fsBinsPerDecade", count(f.bins_per_decade));
  g.global("fsLargestLevel", speed_key(f.largest_level));
  g.global("fsRangeMinParticles", speed_key(f.range_min_particles));
  g.global("fsRangeMaxMass", speed_key(f.range_max_mass));
  g.global("fsCombinedMinParticles", speed_key(f.combined_min_particles));
  g.global("fsCrackMinBreaks", count(f.cracks.params.min_breaks));
  g.global("fsCrackSmoothing", speed_key(f.cracks.params.peak_smoothing_deg));
  g.global("fsCrackProminence", speed_key(f.cracks.params.peak_prominence));
  g.global("fsCrackAxisExclusion", speed_key(f.cracks.params.axis_exclusion_fraction));
  g.global("fsCrackPlateExclusion", speed_key(f.cracks.params.plate_exclusion_fraction));
  g.global("fsCrackBinWidth", f.cracks.params.theta_bins > 0 ? speed_key(180.0 / static_cast<double>(f.cracks.params.theta_bins)) : kNa);
  const auto rule_text = [](const ThresholdRecord& t) {
    return std::string(t.rule == "m2m1_peak" ? "the maximum of $M_2/M_1$" : "the largest fragment crossing the level");
  };
  threshold_macros(g, "vth", f.threshold, rule_text(f.threshold));
  threshold_macros(g, "vthAlt", f.threshold_other, rule_text(f.threshold_other));
  // The study's definitions: v_onset is its v_th; the peaks it reports on their own.
  g.global("fsOnsetLevel", speed_key(f.onset_level));
  threshold_macros(g, "vOnset", f.onset, "the mean largest fragment first below " + speed_key(f.onset_level));
  threshold_macros(g, "vPeakSecond", f.second_peak, "the maximum of the mean second-largest fragment");
  threshold_macros(g, "vPeakMM", f.m2m1_peak, "the maximum of $M_2/M_1$");
  g.global("fsQthreeLargeLo", speed_key(f.q3_large_size_lo));
  g.global("fsQthreeLargeHi", speed_key(f.q3_large_size_hi));
  g.global("fsTwoPartSplit", speed_key(f.two_part_split_mass));
  g.global("fsTwoPartSplitEdge", in_notation(f.two_part_split_edge, notation(f.two_part_split_edge, 0.0)));
  g.global("fsTwoPartMinParticles", speed_key(f.two_part_min_particles));
  g.global("fsTwoPartMinLarge", count(f.two_part_min_large_fragments));
  // The speed nearest v_th (its edge speed at an edge; the middle of the scan when undefined).
  std::size_t near = (f.speed_m_s.size() - 1) / 2;
  if (f.threshold.status != "undefined") {
    double best = INFINITY;
    for (std::size_t k = 0; k < f.speed_m_s.size(); ++k)
      if (std::abs(f.speed_m_s[k] - f.threshold.speed_m_s) < best) {
        best = std::abs(f.speed_m_s[k] - f.threshold.speed_m_s);
        near = k;
      }
  }
  g.global("fsSpeedNearVth", speed_key(f.speed_m_s[near]));
  for (std::size_t k = 0; k < f.speed_m_s.size(); ++k) {
    g.comment("speed " + speed_key(f.speed_m_s[k]) + " m/s");
    speed_macros(g, f, k, speed_key(f.speed_m_s[k]));
  }
  g.comment("the speed nearest v_th");
  speed_macros(g, f, near, "near");
  // The design's speed of the two-part fit (fit --two-part-speed): \fsv{...}{twopart},
  // every key n/a when none is named.
  const auto two_part = std::find(f.speed_m_s.begin(), f.speed_m_s.end(), f.two_part_speed_m_s);
  const bool named = f.two_part_speed_m_s > 0.0 && two_part != f.speed_m_s.end();
  g.global("fsTwoPartSpeed", named ? speed_key(f.two_part_speed_m_s) : kNa);
  g.comment(named ? "the design's speed of the two-part fit" : "no speed of the two-part fit named: n/a");
  g.values_na(!named);
  speed_macros(g, f, named ? static_cast<std::size_t>(two_part - f.speed_m_s.begin()) : 0, "twopart");
  g.values_na(false);
  const std::string body = g.str();

  // Atomic write: temporary in the same folder, fsync, rename, fsync the folder.
  const std::filesystem::path folder = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  const std::filesystem::path tmp = folder / (target.filename().string() + ".tmp." + std::to_string(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot create");
  std::size_t done = 0;
  while (done < body.size()) {
    const ssize_t k = ::write(fd, body.data() + done, body.size() - done);
    if (k <= 0) {
      ::close(fd);
      std::filesystem::remove(tmp);
      throw std::runtime_error(tmp.string() + ": write failed");
    }
    done += static_cast<std::size_t>(k);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(tmp.string() + ": fsync/close failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(target.string() + ": rename failed: " + ec.message());
  }
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace fragsim::stagelib
