// Private to fragsim_io: what the artifact files (artifact_*.cpp) share, the layout's attribute
// names (docs/artifacts.md) and the helpers of provenance, content hash, writer and reader. Not
// installed, not included by any public header.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fragsim/io/artifact.hpp"
#include "fragsim/io/hdf5_handles.hpp"

namespace fragsim::io::detail {

inline constexpr const char* schema_attribute = "fragsim_schema";
inline constexpr const char* schema_version_attribute = "fragsim_schema_version";
inline constexpr const char* provenance_group = "/provenance";
inline constexpr const char* seeds_group = "/provenance/seeds";
inline constexpr const char* created_attribute = "created_utc";
inline constexpr const char* content_hash_attribute = "content_hash";

// ---- provenance (artifact_provenance.cpp) ----------------------------------------------------

/// Fails naming `target` unless schema, stage, code version, inputs and seed names are valid.
void check_provenance(const fs::path& target, const Provenance& p);
/// Schema attributes on the root, provenance attributes on /provenance (docs/artifacts.md).
void write_provenance(const fs::path& out, hid_t f, const Provenance& provenance);
/// The provenance of an artifact, failing on a foreign or incomplete file.
RecordedProvenance read_provenance(const fs::path& path, hid_t f);

// ---- content hash (artifact_content_hash.cpp) ------------------------------------------------

/// Content hash (docs/artifacts.md, "Hashes") of the open file `file_id`; `file` names it in errors.
std::string content_hash(const fs::path& file, hid_t file_id);
/// The names of an object's attributes, sorted.
std::vector<std::string> sorted_attribute_names(hid_t object);

// ---- writer (artifact_writer.cpp) ------------------------------------------------------------

/// Creates every missing group along `path` (without modification times, for stable files).
void ensure_group(const fs::path& target, hid_t file, const std::string& path);
/// Scalar numeric attribute of `type`, replacing any attribute of that name.
void write_numeric_attribute(const fs::path& file, hid_t object, const std::string& name,
                             ElementType type, const void* value);

// ---- reader (artifact_reader.cpp) ------------------------------------------------------------

/// Opens the object at `path`; fails naming file and path if there is none.
H5Handle open_object(const fs::path& file, hid_t file_id, const std::string& path);

/// Scalar numeric attribute of exactly `type`; fails naming file, object and attribute.
template <class T>
T read_numeric_attribute(const fs::path& file, hid_t object, const std::string& object_name,
                         const std::string& name, ElementType type) {
  QuietHdf5Errors quiet;
  const std::string where = "attribute '" + name + "' of '" + object_name + "'";
  if (H5Aexists(object, name.c_str()) <= 0) fail(file, "no " + where);
  H5Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  H5Handle file_type(H5Aget_type(attribute.get()), H5Tclose);
  H5Handle space(H5Aget_space(attribute.get()), H5Sclose);
  if (!file_type.valid() || !space.valid()) fail_hdf5(file, "cannot read " + where);
  if (detail::element_type(file_type.get()) != type ||
      H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
    fail(file, where + " is not a scalar " + std::string(detail::element_type_name(type)));
  }
  T value{};
  if (H5Aread(attribute.get(), detail::native_type(type), &value) < 0) {
    fail_hdf5(file, "cannot read " + where);
  }
  return value;
}

}  // namespace fragsim::io::detail
