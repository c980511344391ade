// Artifacts: the HDF5 files the stages exchange (layout in docs/artifacts.md).
//
// Every artifact carries its schema (name, version) and provenance: stage, resolved parameters and
// their hash, input artifacts and their content hashes, code version, seeds, creation time.
// ArtifactWriter writes "<target>.tmp.<pid>" in the target's folder and renames it onto the target
// in commit(), so a stage killed at any point never leaves a target that make would take as up to
// date. ArtifactReader checks schema, version, dtype, shape, units and finiteness.
//
// Datasets are one-dimensional (N) or two-dimensional (N, columns), of float64, int64, int32 or
// uint8, and each has a `units` attribute: SI unit text ("m", "kg", "m/s", "rad", "Pa"), or "1"
// for dimensionless quantities, ids and flags.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fragsim/engine/vec.hpp"

namespace fragsim::io {

/// An artifact that cannot be written or read; the message starts with the file's path.
class ArtifactError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An artifact a stage read, as recorded in the provenance of what it writes.
struct InputArtifact {
  std::string path;
  std::string content_hash;  ///< SHA-256 hex, see ArtifactReader::content_hash
};

/// What the stage states about the artifact it writes.
struct Provenance {
  std::string schema_name;          ///< e.g. "fragsim.specimen"
  std::int64_t schema_version = 0;  ///< >= 1; bumped on any incompatible layout change
  std::string stage;                ///< e.g. "bond"
  std::string params_toml;          ///< ParamReader::canonical_text()
  std::vector<InputArtifact> inputs;
  std::string code_version;                    ///< e.g. build_code_version()
  std::map<std::string, std::uint64_t> seeds;  ///< named RNG seeds
};

/// Provenance as read back, with what the writer added.
struct RecordedProvenance : Provenance {
  std::string params_hash;   ///< SHA-256 hex of params_toml
  std::string created_utc;   ///< ISO 8601, e.g. "2024-05-01T12:00:00Z"; in no hash
  std::string content_hash;  ///< stored at commit; see ArtifactReader::content_hash
};

/// Writes one artifact atomically. Without commit(), the destructor removes the temporary file.
class ArtifactWriter {
 public:
  /// Creates "<target>.tmp.<pid>" and writes the schema and provenance. The folder must exist.
  ArtifactWriter(std::filesystem::path target, const Provenance& provenance);
  ~ArtifactWriter();
  ArtifactWriter(ArtifactWriter&&) noexcept;
  ArtifactWriter& operator=(ArtifactWriter&&) noexcept;

  /// One-dimensional dataset (N) at `dataset` ("particles/radius_m"; groups are created).
  /// Non-finite doubles are refused.
  void write(std::string_view dataset, std::span<const double> values, std::string_view units);
  void write(std::string_view dataset, std::span<const std::int64_t> values,
             std::string_view units);
  void write(std::string_view dataset, std::span<const std::int32_t> values,
             std::string_view units);
  void write(std::string_view dataset, std::span<const std::uint8_t> values,
             std::string_view units);

  /// Two-dimensional dataset (N, columns) from row-major `values` (size N * columns).
  void write_rows(std::string_view dataset, std::span<const double> values, std::size_t columns,
                  std::string_view units);
  void write_rows(std::string_view dataset, std::span<const std::int64_t> values,
                  std::size_t columns, std::string_view units);
  void write_rows(std::string_view dataset, std::span<const std::int32_t> values,
                  std::size_t columns, std::string_view units);
  void write_rows(std::string_view dataset, std::span<const std::uint8_t> values,
                  std::size_t columns, std::string_view units);

  /// (N, 3) from vectors; (N, 4) from quaternions as x, y, z, w.
  void write(std::string_view dataset, std::span<const Vec3> values, std::string_view units);
  void write(std::string_view dataset, std::span<const Quat> values, std::string_view units);

  /// Scalar attribute on a group or dataset ("/" is the root; groups are created). Numeric
  /// attributes carry no units attribute: their names end in the unit (diameter_m, n_particles).
  void set_attribute(std::string_view object, std::string_view name, std::string_view value);
  void set_attribute(std::string_view object, std::string_view name, double value);
  void set_attribute(std::string_view object, std::string_view name, std::int64_t value);
  template <std::integral I>
  void set_attribute(std::string_view object, std::string_view name, I value) {
    set_attribute(object, name, static_cast<std::int64_t>(value));
  }

  /// Stores the content hash, flushes, closes, syncs and renames onto the target. Once.
  void commit();

  [[nodiscard]] const std::filesystem::path& target() const;
  [[nodiscard]] const std::filesystem::path& temporary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Row count not checked.
inline constexpr std::optional<std::size_t> any_rows = std::nullopt;

/// Reads one artifact, checking everything it hands out.
class ArtifactReader {
 public:
  /// Opens `path`; fails if it is missing, not HDF5, truncated, not a fragsim artifact, or of
  /// another schema or version.
  ArtifactReader(std::filesystem::path path, std::string_view schema_name,
                 std::int64_t schema_version);
  /// Opens any fragsim artifact, whatever its schema (to hash an input, to inspect).
  static ArtifactReader open_any(std::filesystem::path path);

  ~ArtifactReader();
  ArtifactReader(ArtifactReader&&) noexcept;
  ArtifactReader& operator=(ArtifactReader&&) noexcept;

  [[nodiscard]] const std::filesystem::path& path() const;
  [[nodiscard]] const RecordedProvenance& provenance() const;

  [[nodiscard]] bool has(std::string_view object) const;
  /// Dimensions of a dataset: {N} or {N, columns}.
  [[nodiscard]] std::vector<std::size_t> shape(std::string_view dataset) const;

  /// One-dimensional dataset of T with the given units (and N rows when `rows` is given).
  /// T: double, std::int64_t, std::int32_t, std::uint8_t. Doubles must be finite.
  template <class T>
  [[nodiscard]] std::vector<T> read(std::string_view dataset, std::string_view units,
                                    std::optional<std::size_t> rows = any_rows) const;
  /// Two-dimensional dataset (N, columns), row-major.
  template <class T>
  [[nodiscard]] std::vector<T> read_rows(std::string_view dataset, std::size_t columns,
                                         std::string_view units,
                                         std::optional<std::size_t> rows = any_rows) const;
  [[nodiscard]] std::vector<Vec3> read_vec3(std::string_view dataset, std::string_view units,
                                            std::optional<std::size_t> rows = any_rows) const;
  [[nodiscard]] std::vector<Quat> read_quat(std::string_view dataset, std::string_view units,
                                            std::optional<std::size_t> rows = any_rows) const;

  [[nodiscard]] std::string string_attribute(std::string_view object, std::string_view name) const;
  [[nodiscard]] double double_attribute(std::string_view object, std::string_view name) const;
  [[nodiscard]] std::int64_t int_attribute(std::string_view object, std::string_view name) const;

  /// SHA-256 hex over every dataset and attribute except created_utc and the stored hash, in name
  /// order (docs/artifacts.md): equal for identical runs, different when any value differs.
  /// Computed once per reader (the file is opened read-only) and kept for as_input().
  [[nodiscard]] std::string content_hash() const;
  /// Fails unless content_hash() equals the hash stored at commit (file changed since). Every
  /// stage calls it on each input after reading it and before using it: the reads'
  /// own checks name the dataset of a malformed value, this catches any other change.
  void verify_content_hash() const;
  /// The input record for a downstream artifact: this path and its content hash.
  [[nodiscard]] InputArtifact as_input() const;

 private:
  struct Impl;
  explicit ArtifactReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fragsim::io
