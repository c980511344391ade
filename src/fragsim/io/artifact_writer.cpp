// ArtifactWriter: datasets and attributes into "<target>.tmp.<pid>", the content hash and an atomic
// rename onto the target at commit.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fragsim/io/artifact_internal.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using detail::content_hash_attribute;
using detail::ElementType;
using detail::fail;
using detail::fail_hdf5;
using detail::H5Handle;
using detail::open_object;
using detail::provenance_group;
using detail::QuietHdf5Errors;
using detail::write_numeric_attribute;

/// Flushes a file or folder to disk.
void sync_path(const fs::path& path, const fs::path& file_for_errors) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    fail(file_for_errors, "cannot sync '" + path.string() + "' to disk");
  }
  ::close(fd);
}

}  // namespace

namespace detail {

void write_numeric_attribute(const fs::path& file, hid_t object, const std::string& name,
                             ElementType type, const void* value) {
  QuietHdf5Errors quiet;
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attribute(H5Acreate2(object, name.c_str(), detail::file_type(type), space.get(),
                                H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute.get(), detail::native_type(type), value) < 0) {
    fail_hdf5(file, "cannot write attribute '" + name + "'");
  }
}

void ensure_group(const fs::path& target, hid_t file, const std::string& path) {
  if (path == "/") return;
  QuietHdf5Errors quiet;
  H5Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(gcpl.get(), false);
  for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Handle group(H5Gcreate2(file, prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                     H5Gclose);
      if (!group.valid()) fail_hdf5(target, "cannot create group '" + prefix + "'");
    }
    if (slash == std::string::npos) return;
  }
}

}  // namespace detail

struct ArtifactWriter::Impl {
  fs::path target;
  fs::path temporary;
  H5Handle file;
  bool committed = false;

  H5Handle object_for_attribute(std::string_view object) {
    const std::string path = detail::object_path(target, object);
    if (!detail::path_exists(file.get(), path)) detail::ensure_group(target, file.get(), path);
    return open_object(target, file.get(), path);
  }

  void check_open() const {
    if (committed)
      throw std::logic_error("ArtifactWriter: " + target.string() + " already committed");
  }

  template <class T>
  void write_dataset(std::string_view name, std::span<const T> values, std::size_t columns,
                     bool two_dimensional, std::string_view units) {
    check_open();
    const std::string path = detail::object_path(target, name);
    if (path == "/") fail(target, "a dataset needs a name");
    if (columns == 0 || values.size() % columns != 0) {
      fail(target, "dataset '" + path + "': " + std::to_string(values.size()) +
                       " values do not fill rows of " + std::to_string(columns));
    }
    if (units.empty()) fail(target, "dataset '" + path + "': units must not be empty (use \"1\")");
    if constexpr (std::is_same_v<T, double>) {
      const auto bad =
          std::find_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
      if (bad != values.end()) {
        const auto index = static_cast<std::size_t>(bad - values.begin());
        std::ostringstream what;
        what << "dataset '" << path << "': refusing to write a non-finite value (" << *bad
             << ") at row " << index / columns;
        fail(target, what.str());
      }
    }
    const std::string parent = path.substr(0, path.rfind('/'));
    detail::ensure_group(target, file.get(), parent.empty() ? "/" : parent);
    QuietHdf5Errors quiet;
    if (H5Lexists(file.get(), path.c_str(), H5P_DEFAULT) > 0) {
      fail(target, "dataset '" + path + "' is written twice");
    }
    const std::vector<hsize_t> dims = two_dimensional
                                          ? std::vector<hsize_t>{values.size() / columns, columns}
                                          : std::vector<hsize_t>{values.size()};
    constexpr ElementType element = detail::element_type_of<T>();
    H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(dcpl.get(), false);
    H5Handle dataset(H5Dcreate2(file.get(), path.c_str(), detail::file_type(element), space.get(),
                                H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                     H5Dclose);
    if (!dataset.valid()) fail_hdf5(target, "cannot create dataset '" + path + "'");
    if (!values.empty() && H5Dwrite(dataset.get(), detail::native_type(element), H5S_ALL, H5S_ALL,
                                    H5P_DEFAULT, values.data()) < 0) {
      fail_hdf5(target, "cannot write dataset '" + path + "'");
    }
    detail::write_string_attribute(target, dataset.get(), "units", units);
  }
};

ArtifactWriter::ArtifactWriter(fs::path target, const Provenance& provenance)
    : impl_(std::make_unique<Impl>()) {
  impl_->target = std::move(target);
  const fs::path& out = impl_->target;
  detail::check_provenance(out, provenance);
  const fs::path folder = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) fail(out, "folder '" + folder.string() + "' does not exist");
  impl_->temporary = out;
  impl_->temporary += ".tmp." + std::to_string(::getpid());

  QuietHdf5Errors quiet;
  H5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);  // closing the file closes everything in it
  impl_->file = H5Handle(
      H5Fcreate(impl_->temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!impl_->file.valid()) {
    fail_hdf5(out, "cannot create temporary file '" + impl_->temporary.string() + "'");
  }

  try {
    detail::write_provenance(impl_->target, impl_->file.get(), provenance);
  } catch (...) {  // the destructor will not run: remove the temporary here
    impl_->file.close();
    std::error_code ignored;
    fs::remove(impl_->temporary, ignored);
    throw;
  }
}

ArtifactWriter::~ArtifactWriter() {
  if (!impl_ || impl_->committed) return;
  impl_->file.close();
  std::error_code ec;
  fs::remove(impl_->temporary, ec);
}

ArtifactWriter::ArtifactWriter(ArtifactWriter&&) noexcept = default;
ArtifactWriter& ArtifactWriter::operator=(ArtifactWriter&& other) noexcept {
  if (this != &other) {
    ArtifactWriter discarded(std::move(*this));  // removes our temporary unless committed
    impl_ = std::move(other.impl_);
  }
  return *this;
}

void ArtifactWriter::write(std::string_view d, std::span<const double> v, std::string_view u) {
  impl_->write_dataset(d, v, 1, false, u);
}
void ArtifactWriter::write(std::string_view d, std::span<const std::int64_t> v,
                           std::string_view u) {
  impl_->write_dataset(d, v, 1, false, u);
}
void ArtifactWriter::write(std::string_view d, std::span<const std::int32_t> v,
                           std::string_view u) {
  impl_->write_dataset(d, v, 1, false, u);
}
void ArtifactWriter::write(std::string_view d, std::span<const std::uint8_t> v,
                           std::string_view u) {
  impl_->write_dataset(d, v, 1, false, u);
}
void ArtifactWriter::write_rows(std::string_view d, std::span<const double> v, std::size_t c,
                                std::string_view u) {
  impl_->write_dataset(d, v, c, true, u);
}
void ArtifactWriter::write_rows(std::string_view d, std::span<const std::int64_t> v, std::size_t c,
                                std::string_view u) {
  impl_->write_dataset(d, v, c, true, u);
}
void ArtifactWriter::write_rows(std::string_view d, std::span<const std::int32_t> v, std::size_t c,
                                std::string_view u) {
  impl_->write_dataset(d, v, c, true, u);
}
void ArtifactWriter::write_rows(std::string_view d, std::span<const std::uint8_t> v, std::size_t c,
                                std::string_view u) {
  impl_->write_dataset(d, v, c, true, u);
}

void ArtifactWriter::write(std::string_view d, std::span<const Vec3> v, std::string_view u) {
  std::vector<double> flat;
  flat.reserve(3 * v.size());
  for (const auto& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  impl_->write_dataset<double>(d, flat, 3, true, u);
}

void ArtifactWriter::write(std::string_view d, std::span<const Quat> v, std::string_view u) {
  std::vector<double> flat;
  flat.reserve(4 * v.size());
  for (const auto& q : v) flat.insert(flat.end(), {q.x(), q.y(), q.z(), q.w()});
  impl_->write_dataset<double>(d, flat, 4, true, u);
}

void ArtifactWriter::set_attribute(std::string_view object, std::string_view name,
                                   std::string_view value) {
  impl_->check_open();
  H5Handle target = impl_->object_for_attribute(object);
  detail::write_string_attribute(impl_->target, target.get(), std::string(name), value);
}

void ArtifactWriter::set_attribute(std::string_view object, std::string_view name, double value) {
  impl_->check_open();
  if (!std::isfinite(value)) {
    fail(impl_->target, "refusing to write non-finite attribute '" + std::string(name) + "'");
  }
  H5Handle target = impl_->object_for_attribute(object);
  write_numeric_attribute(impl_->target, target.get(), std::string(name), ElementType::float64,
                          &value);
}

void ArtifactWriter::set_attribute(std::string_view object, std::string_view name,
                                   std::int64_t value) {
  impl_->check_open();
  H5Handle target = impl_->object_for_attribute(object);
  write_numeric_attribute(impl_->target, target.get(), std::string(name), ElementType::int64,
                          &value);
}

void ArtifactWriter::commit() {
  impl_->check_open();
  const fs::path& out = impl_->target;
  {
    const std::string hash = detail::content_hash(out, impl_->file.get());
    H5Handle group = open_object(out, impl_->file.get(), provenance_group);
    detail::write_string_attribute(out, group.get(), content_hash_attribute, hash);
  }
  {
    QuietHdf5Errors quiet;
    if (H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) < 0 || impl_->file.close() < 0) {
      fail_hdf5(out, "cannot flush and close '" + impl_->temporary.string() + "'");
    }
  }
  sync_path(impl_->temporary, out);
  std::error_code ec;
  fs::rename(impl_->temporary, out, ec);  // atomic within one file system
  if (ec) fail(out, "cannot rename '" + impl_->temporary.string() + "' onto it: " + ec.message());
  impl_->committed = true;
  sync_path(out.parent_path().empty() ? fs::path(".") : out.parent_path(), out);
}

const fs::path& ArtifactWriter::target() const { return impl_->target; }
const fs::path& ArtifactWriter::temporary() const { return impl_->temporary; }

}  // namespace fragsim::io
