// ArtifactReader: opens an artifact read-only, reads its provenance and checks schema, version,
// dtype, shape, units and finiteness of what it reads.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fragsim/io/artifact_internal.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using detail::ElementType;
using detail::fail;
using detail::fail_hdf5;
using detail::H5Handle;
using detail::open_object;
using detail::QuietHdf5Errors;
using detail::read_numeric_attribute;

}  // namespace

H5Handle detail::open_object(const fs::path& file, hid_t file_id, const std::string& path) {
  if (!detail::path_exists(file_id, path)) fail(file, "no object '" + path + "'");
  QuietHdf5Errors quiet;
  H5Handle object(H5Oopen(file_id, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail_hdf5(file, "cannot open '" + path + "'");
  return object;
}

struct ArtifactReader::Impl {
  fs::path path;
  H5Handle file;
  RecordedProvenance provenance;
  mutable std::optional<std::string> hash;  ///< content hash, computed once (the file is read-only)

  const std::string& content_hash() const {
    if (!hash) hash = detail::content_hash(path, file.get());
    return *hash;
  }

  template <class T>
  std::vector<T> read_dataset(std::string_view name, std::size_t columns, bool two_dimensional,
                              std::string_view units, std::optional<std::size_t> rows) const {
    const std::string ds = detail::object_path(path, name);
    const detail::DatasetInfo info = detail::dataset_info(path, file.get(), ds);
    constexpr ElementType expected_type = detail::element_type_of<T>();
    if (info.type != expected_type) {
      fail(path, "dataset '" + ds + "' has type " +
                     std::string(detail::element_type_name(info.type)) + ", expected " +
                     std::string(detail::element_type_name(expected_type)));
    }
    const std::string n = rows ? std::to_string(*rows) : "N";
    const std::string expected_shape =
        two_dimensional ? "(" + n + ", " + std::to_string(columns) + ")" : "(" + n + ")";
    const bool shape_ok = info.dims.size() == (two_dimensional ? 2U : 1U) &&
                          (!two_dimensional || info.dims[1] == columns) &&
                          (!rows || info.dims[0] == *rows);
    if (!shape_ok) {
      fail(path, "dataset '" + ds + "' has shape " + detail::shape_text(info.dims) + ", expected " +
                     expected_shape);
    }
    QuietHdf5Errors quiet;
    H5Handle dataset(H5Dopen2(file.get(), ds.c_str(), H5P_DEFAULT), H5Dclose);
    const auto stored_units = detail::read_string_attribute(path, dataset.get(), ds, "units");
    if (!stored_units) fail(path, "dataset '" + ds + "' has no 'units' attribute");
    if (*stored_units != units) {
      fail(path, "dataset '" + ds + "' has units '" + *stored_units + "', expected '" +
                     std::string(units) + "'");
    }
    std::vector<T> values(info.dims[0] * (two_dimensional ? columns : 1));
    if (!values.empty() && H5Dread(dataset.get(), detail::native_type(expected_type), H5S_ALL,
                                   H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      fail_hdf5(path, "cannot read dataset '" + ds + "'");
    }
    if constexpr (std::is_same_v<T, double>) {
      const auto bad =
          std::find_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
      if (bad != values.end()) {
        std::ostringstream what;
        what << "dataset '" << ds << "' contains a non-finite value (" << *bad << ") at row "
             << static_cast<std::size_t>(bad - values.begin()) / (two_dimensional ? columns : 1);
        fail(path, what.str());
      }
    }
    return values;
  }
};

ArtifactReader::ArtifactReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ArtifactReader ArtifactReader::open_any(fs::path path) {
  auto impl = std::make_unique<Impl>();
  impl->path = std::move(path);
  impl->file = detail::open_hdf5_read_only(impl->path);
  impl->provenance = detail::read_provenance(impl->path, impl->file.get());
  return ArtifactReader(std::move(impl));
}

ArtifactReader::ArtifactReader(fs::path path, std::string_view schema_name,
                               std::int64_t schema_version)
    : ArtifactReader(open_any(std::move(path))) {
  const RecordedProvenance& p = impl_->provenance;
  if (p.schema_name != schema_name) {
    fail(impl_->path,
         "is a '" + p.schema_name + "' artifact, expected '" + std::string(schema_name) + "'");
  }
  if (p.schema_version != schema_version) {
    fail(impl_->path, "has schema version " + std::to_string(p.schema_version) + " of '" +
                          p.schema_name + "', this code reads version " +
                          std::to_string(schema_version));
  }
}

ArtifactReader::~ArtifactReader() = default;
ArtifactReader::ArtifactReader(ArtifactReader&&) noexcept = default;
ArtifactReader& ArtifactReader::operator=(ArtifactReader&&) noexcept = default;

const fs::path& ArtifactReader::path() const { return impl_->path; }
const RecordedProvenance& ArtifactReader::provenance() const { return impl_->provenance; }

bool ArtifactReader::has(std::string_view object) const {
  return detail::path_exists(impl_->file.get(), detail::object_path(impl_->path, object));
}

std::vector<std::size_t> ArtifactReader::shape(std::string_view dataset) const {
  const auto info = detail::dataset_info(impl_->path, impl_->file.get(),
                                         detail::object_path(impl_->path, dataset));
  return {info.dims.begin(), info.dims.end()};
}

template <class T>
std::vector<T> ArtifactReader::read(std::string_view dataset, std::string_view units,
                                    std::optional<std::size_t> rows) const {
  return impl_->read_dataset<T>(dataset, 1, false, units, rows);
}

template <class T>
std::vector<T> ArtifactReader::read_rows(std::string_view dataset, std::size_t columns,
                                         std::string_view units,
                                         std::optional<std::size_t> rows) const {
  return impl_->read_dataset<T>(dataset, columns, true, units, rows);
}

std::vector<Vec3> ArtifactReader::read_vec3(std::string_view dataset, std::string_view units,
                                            std::optional<std::size_t> rows) const {
  const auto flat = read_rows<double>(dataset, 3, units, rows);
  std::vector<Vec3> out(flat.size() / 3);
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = Vec3(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]);
  return out;
}

std::vector<Quat> ArtifactReader::read_quat(std::string_view dataset, std::string_view units,
                                            std::optional<std::size_t> rows) const {
  const auto flat = read_rows<double>(dataset, 4, units, rows);
  std::vector<Quat> out(flat.size() / 4);
  for (std::size_t k = 0; k < out.size(); ++k) {  // stored x, y, z, w; Eigen takes w first
    out[k] = Quat(flat[4 * k + 3], flat[4 * k], flat[4 * k + 1], flat[4 * k + 2]);
  }
  return out;
}

std::string ArtifactReader::string_attribute(std::string_view object, std::string_view name) const {
  const std::string path = detail::object_path(impl_->path, object);
  H5Handle target = open_object(impl_->path, impl_->file.get(), path);
  auto value = detail::read_string_attribute(impl_->path, target.get(), path, std::string(name));
  if (!value) fail(impl_->path, "no attribute '" + std::string(name) + "' of '" + path + "'");
  return *value;
}

double ArtifactReader::double_attribute(std::string_view object, std::string_view name) const {
  const std::string path = detail::object_path(impl_->path, object);
  H5Handle target = open_object(impl_->path, impl_->file.get(), path);
  const double value = read_numeric_attribute<double>(impl_->path, target.get(), path,
                                                      std::string(name), ElementType::float64);
  if (!std::isfinite(value)) {
    fail(impl_->path, "attribute '" + std::string(name) + "' of '" + path + "' is not finite");
  }
  return value;
}

std::int64_t ArtifactReader::int_attribute(std::string_view object, std::string_view name) const {
  const std::string path = detail::object_path(impl_->path, object);
  H5Handle target = open_object(impl_->path, impl_->file.get(), path);
  return read_numeric_attribute<std::int64_t>(impl_->path, target.get(), path, std::string(name),
                                              ElementType::int64);
}

std::string ArtifactReader::content_hash() const { return impl_->content_hash(); }

void ArtifactReader::verify_content_hash() const {
  const std::string& actual = impl_->content_hash();
  if (actual != impl_->provenance.content_hash) {
    fail(impl_->path, "content hash " + actual + " differs from the one stored at commit (" +
                          impl_->provenance.content_hash +
                          "): the file changed after it was written");
  }
}

InputArtifact ArtifactReader::as_input() const {
  return InputArtifact{impl_->path.string(), impl_->content_hash()};
}

template std::vector<double> ArtifactReader::read<double>(std::string_view, std::string_view,
                                                          std::optional<std::size_t>) const;
template std::vector<std::int64_t> ArtifactReader::read<std::int64_t>(
    std::string_view, std::string_view, std::optional<std::size_t>) const;
template std::vector<std::int32_t> ArtifactReader::read<std::int32_t>(
    std::string_view, std::string_view, std::optional<std::size_t>) const;
template std::vector<std::uint8_t> ArtifactReader::read<std::uint8_t>(
    std::string_view, std::string_view, std::optional<std::size_t>) const;
template std::vector<double> ArtifactReader::read_rows<double>(std::string_view, std::size_t,
                                                               std::string_view,
                                                               std::optional<std::size_t>) const;
template std::vector<std::int64_t> ArtifactReader::read_rows<std::int64_t>(
    std::string_view, std::size_t, std::string_view, std::optional<std::size_t>) const;
template std::vector<std::int32_t> ArtifactReader::read_rows<std::int32_t>(
    std::string_view, std::size_t, std::string_view, std::optional<std::size_t>) const;
template std::vector<std::uint8_t> ArtifactReader::read_rows<std::uint8_t>(
    std::string_view, std::size_t, std::string_view, std::optional<std::size_t>) const;

}  // namespace fragsim::io
