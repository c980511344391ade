// Typed, validated parameters from TOML files.
//
// A run's parameters are base files, each loaded as one section named after the file
// (params/material.toml -> "material.*"), and optionally a scale file whose tables name sections
// and which may only replace keys that exist (counts and sizes: smoke, paper, ...). A stage reads
// what it needs through a ParamReader, which checks type and range of every key, records what it
// read (defaults included) and, in finish(), rejects keys nobody read. The reader's canonical text
// is what the stage records in its artifact and hashes.
//
// Every failure is a ParamError whose message names the file, the key as written in that file,
// and what was expected:
//   params/material.toml: key 'beams.youngs_modulus_Pa': expected a number > 0, got -3
#pragma once

#include <concepts>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fragsim::io {

/// A parameter file or value that cannot be used. The message names file, key and expectation.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Allowed interval of a numeric parameter (and of each element of a numeric array).
struct Range {
  std::optional<double> lower, upper;  ///< empty: unbounded on that side
  bool lower_inclusive = true;
  bool upper_inclusive = true;

  static Range any() { return {}; }
  static Range greater_than(double x) { return {x, std::nullopt, false, true}; }  ///< (x, inf)
  static Range at_least(double x) { return {x, std::nullopt, true, true}; }       ///< [x, inf)
  static Range closed(double a, double b) { return {a, b, true, true}; }          ///< [a, b]
  static Range half_open(double a, double b) { return {a, b, true, false}; }      ///< [a, b)
  static Range open(double a, double b) { return {a, b, false, false}; }          ///< (a, b)

  [[nodiscard]] bool unbounded() const { return !lower && !upper; }
  [[nodiscard]] bool contains(double v) const;
  /// "> 0", ">= 1", "in [0, 0.5)"; empty when unbounded.
  [[nodiscard]] std::string describe() const;
};

/// What apply_overrides does with a scale-file section whose base file is not loaded.
enum class OverrideScope {
  all_sections,     ///< error: every section of the scale file must be loaded (full check)
  loaded_sections,  ///< skip it: a stage that loads only the base files it depends on
};

/// Merged parameters of one run, with the file each value came from.
class ParamSet {
 public:
  ParamSet();
  ~ParamSet();
  ParamSet(ParamSet&&) noexcept;
  ParamSet& operator=(ParamSet&&) noexcept;

  /// Loads a base file as section `section` (default: the file name's stem). Each section once.
  void add_file(const std::filesystem::path& file, std::string section = {});
  /// Applies a scale file: each top-level table names a section; each of its keys must already
  /// exist there (a value replaces a value, a table merges into a table).
  void apply_overrides(const std::filesystem::path& file,
                       OverrideScope scope = OverrideScope::all_sections);

  /// Overrides one existing key ("beams.elastic.bending_variant") with a value given in TOML
  /// syntax ("\"printed\"", "true"), for a stage whose command line picks it; `source` (the option)
  /// is what a message about the key names. Fails like a scale file's override would.
  void override_value(std::string_view dotted_key, std::string_view toml_value, std::string_view source);

  [[nodiscard]] std::vector<std::string> sections() const;
  /// Canonical text of everything loaded (see ParamReader::canonical_text).
  [[nodiscard]] std::string canonical_text() const;
  /// The same for the keys under the dotted prefixes in `scope` only (a ParamReader's scope):
  /// what a stage reading that scope depends on (the DAG's parameter stamps, fragsim-params).
  [[nodiscard]] std::string canonical_text(const std::vector<std::string>& scope) const;
  /// Throws one ParamError listing every key loaded that lies under none of the dotted prefixes in
  /// `scopes` (every stage's together): a key or section no stage reads, which a stage's own
  /// finish() cannot see when another stage's scope covers the rest of its file.
  void refuse_keys_outside(const std::vector<std::string>& scopes) const;

 private:
  friend class ParamReader;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Base files (each its own section) plus an optional scale file applied on top.
[[nodiscard]] ParamSet load_params(const std::vector<std::filesystem::path>& base_files,
                                   const std::optional<std::filesystem::path>& scale_file = {},
                                   OverrideScope scope = OverrideScope::all_sections);

/// Types a parameter can be read as. TOML integers are accepted where a double is asked for.
template <class T>
concept ParamValue = std::same_as<T, double> || std::same_as<T, std::int64_t> ||
    std::same_as<T, bool> || std::same_as<T, std::string> || std::same_as<T, std::vector<double>> ||
    std::same_as<T, std::vector<std::int64_t>>;

/// Reads and validates the keys of a ParamSet, records them, and rejects keys nobody read.
/// Keys are full dotted paths ("material.beams.youngs_modulus_Pa"). The ParamSet must outlive it.
class ParamReader {
 public:
  /// Reads keys under the dotted prefixes in `scope` ("material", "material.particles"); all of
  /// the set when empty. finish() and canonical_text() cover exactly that scope.
  explicit ParamReader(const ParamSet& params, std::vector<std::string> scope = {});
  ~ParamReader();
  ParamReader(ParamReader&&) noexcept;
  ParamReader& operator=(ParamReader&&) noexcept;

  /// The value at `key`; `range` applies to numbers (each element of numeric arrays).
  template <ParamValue T>
  T require(std::string_view key, Range range = Range::any());

  /// The value at `key`, or `fallback` (recorded as if it had been given) when the key is absent.
  template <ParamValue T>
  T optional(std::string_view key, T fallback, Range range = Range::any());

  /// A string that must be one of `allowed`.
  std::string choice(std::string_view key, std::initializer_list<std::string_view> allowed);

  /// A string enum mapped to E: choice<Integrator>("impact.integrator", {{"gear6", ...}, ...}).
  template <class E>
  E choice(std::string_view key, std::initializer_list<std::pair<std::string_view, E>> options) {
    std::vector<std::string_view> names;
    for (const auto& option : options) names.push_back(option.first);
    const std::string name = choice_among(key, names);
    for (const auto& option : options) {
      if (option.first == name) return option.second;
    }
    throw std::logic_error("unreachable: choice not in options");
  }

  /// Fails with one ParamError listing every key in scope that was never read.
  void finish();

  /// Rejects a value that was read but fails a check the reader cannot express (an array's
  /// length, a relation between keys): ParamError naming the file the value came from and the key.
  [[noreturn]] void reject(std::string_view key, const std::string& expected, const std::string& got) const;

  /// Rejects a value whose consequence only the run can show (a time step its damping makes
  /// unstable, a shape that carves nothing): ParamError "<file>: key '<key>': <why>".
  [[noreturn]] void refuse(std::string_view key, const std::string& why) const;
  /// Resolved parameters (every key read, defaults included) as TOML: one `full.dotted.key = value`
  /// line per value, sorted by key, numbers in shortest round-trip form. Needs finish().
  [[nodiscard]] std::string canonical_text() const;
  /// SHA-256 hex of canonical_text().
  [[nodiscard]] std::string hash() const;

 private:
  std::string choice_among(std::string_view key, const std::vector<std::string_view>& allowed);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fragsim::io
