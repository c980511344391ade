#include "fragsim/io/artifact.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <ctime>
#include <functional>
#include <sstream>

#include "fragsim/io/hash.hpp"
#include "fragsim/io/hdf5_handles.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using detail::ElementType;
using detail::fail;
using detail::fail_hdf5;
using detail::H5Handle;
using detail::QuietHdf5Errors;

// Hashes feed raw little-endian bytes; the pipeline targets x86-64.
static_assert(std::endian::native == std::endian::little, "content hashes assume little endian");

constexpr const char* schema_attribute = "fragsim_schema";
constexpr const char* schema_version_attribute = "fragsim_schema_version";
constexpr const char* provenance_group = "/provenance";
constexpr const char* seeds_group = "/provenance/seeds";
constexpr const char* created_attribute = "created_utc";
constexpr const char* content_hash_attribute = "content_hash";

std::string now_utc_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

bool is_bare_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

/// "<hash>  <path>" lines, the format of sha256sum.
std::string inputs_text(const std::vector<InputArtifact>& inputs) {
  std::string out;
  for (const auto& input : inputs) out += input.content_hash + "  " + input.path + "\n";
  return out;
}

std::vector<InputArtifact> parse_inputs(const fs::path& file, const std::string& text) {
  std::vector<InputArtifact> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.size() < 67 || line.compare(64, 2, "  ") != 0 || !is_sha256_hex(line.substr(0, 64))) {
      fail(file, "malformed provenance input line '" + line + "'");
    }
    out.push_back(InputArtifact{line.substr(66), line.substr(0, 64)});
  }
  return out;
}

void check_provenance(const fs::path& target, const Provenance& p) {
  const auto refuse = [&](const std::string& why) { fail(target, "invalid provenance: " + why); };
  if (!is_bare_name(p.schema_name)) refuse("schema name '" + p.schema_name + "'");
  if (p.schema_version < 1) refuse("schema version must be >= 1");
  if (!is_bare_name(p.stage)) refuse("stage name '" + p.stage + "'");
  if (p.code_version.empty()) refuse("empty code version");
  for (const auto& input : p.inputs) {
    if (!is_sha256_hex(input.content_hash))
      refuse("input '" + input.path + "' has no SHA-256 hash");
    if (input.path.empty() || input.path.find('\n') != std::string::npos) {
      refuse("input path '" + input.path + "'");
    }
  }
  for (const auto& [name, seed] : p.seeds) {
    if (!is_bare_name(name)) refuse("seed name '" + name + "'");
  }
}

/// Flushes a file or folder to disk.
void sync_path(const fs::path& path, const fs::path& file_for_errors) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    fail(file_for_errors, "cannot sync '" + path.string() + "' to disk");
  }
  ::close(fd);
}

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

H5Handle open_object(const fs::path& file, hid_t file_id, const std::string& path) {
  if (!detail::path_exists(file_id, path)) fail(file, "no object '" + path + "'");
  QuietHdf5Errors quiet;
  H5Handle object(H5Oopen(file_id, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail_hdf5(file, "cannot open '" + path + "'");
  return object;
}

std::vector<std::string> sorted_attribute_names(hid_t object) {
  std::vector<std::string> names;
  hsize_t index = 0;
  H5Aiterate2(
      object, H5_INDEX_NAME, H5_ITER_INC, &index,
      [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> sorted_link_names(const fs::path& file, hid_t group) {
  H5G_info_t info{};
  if (H5Gget_info(group, &info) < 0) fail_hdf5(file, "cannot list a group");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (length < 0) fail_hdf5(file, "cannot list a group");
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(length));
    names.push_back(std::move(name));
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// Content hash (docs/artifacts.md, "Hashes"): every group, dataset and attribute in name order,
/// each field length-prefixed, except the creation time and the stored hash itself.
class ContentHasher {
 public:
  explicit ContentHasher(const fs::path& file) : file_(file) { field("fragsim-content-hash-v1"); }

  std::string hash(hid_t file_id) {
    QuietHdf5Errors quiet;
    H5Handle root(H5Oopen(file_id, "/", H5P_DEFAULT), H5Oclose);
    visit(root.get(), "/");
    return sha_.hex_digest();
  }

 private:
  void field(std::string_view bytes) {
    const std::uint64_t length = bytes.size();
    sha_.update(std::as_bytes(std::span(&length, 1)));
    sha_.update(bytes);
  }
  void field(std::span<const std::byte> bytes) {
    const std::uint64_t length = bytes.size();
    sha_.update(std::as_bytes(std::span(&length, 1)));
    sha_.update(bytes);
  }

  static bool excluded(const std::string& object, const std::string& attribute) {
    return object == provenance_group &&
           (attribute == created_attribute || attribute == content_hash_attribute);
  }

  void visit(hid_t object, const std::string& path) {
    const H5I_type_t kind = H5Iget_type(object);
    if (kind == H5I_GROUP) {
      field("group");
      field(path);
      attributes(object, path);
      for (const auto& name : sorted_link_names(file_, object)) {
        const std::string child_path = (path == "/" ? "/" : path + "/") + name;
        H5Handle child(H5Oopen(object, name.c_str(), H5P_DEFAULT), H5Oclose);
        if (!child.valid()) fail_hdf5(file_, "cannot open '" + child_path + "' for hashing");
        visit(child.get(), child_path);
      }
    } else if (kind == H5I_DATASET) {
      field("dataset");
      field(path);
      dataset(object, path);
      attributes(object, path);
    } else {
      fail(file_, "'" + path + "' is neither a group nor a dataset");
    }
  }

  void numeric(hid_t type, hid_t space, const std::string& what,
               const std::function<herr_t(hid_t, void*)>& read) {
    const ElementType element = detail::element_type(type);
    if (element == ElementType::other) fail(file_, what + " has an unsupported type");
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    std::vector<std::byte> bytes(count * detail::element_size(element));
    if (!bytes.empty() && read(detail::native_type(element), bytes.data()) < 0) {
      fail_hdf5(file_, "cannot read " + what + " for hashing");
    }
    field(detail::element_type_name(element));
    field(std::as_bytes(std::span(dims)));
    field(bytes);
  }

  void dataset(hid_t dataset_id, const std::string& path) {
    H5Handle type(H5Dget_type(dataset_id), H5Tclose);
    H5Handle space(H5Dget_space(dataset_id), H5Sclose);
    numeric(type.get(), space.get(), "dataset '" + path + "'", [&](hid_t memory, void* buffer) {
      return H5Dread(dataset_id, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
    });
  }

  void attributes(hid_t object, const std::string& path) {
    for (const auto& name : sorted_attribute_names(object)) {
      if (excluded(path, name)) continue;
      field("attribute");
      field(name);
      H5Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
      H5Handle type(H5Aget_type(attribute.get()), H5Tclose);
      H5Handle space(H5Aget_space(attribute.get()), H5Sclose);
      const std::string what = "attribute '" + name + "' of '" + path + "'";
      if (H5Tget_class(type.get()) == H5T_STRING) {
        field("string");
        field(*detail::read_string_attribute(file_, object, path, name));
      } else {
        numeric(type.get(), space.get(), what, [&](hid_t memory, void* buffer) {
          return H5Aread(attribute.get(), memory, buffer);
        });
      }
    }
  }

  const fs::path& file_;
  Sha256 sha_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// ArtifactWriter

struct ArtifactWriter::Impl {
  fs::path target;
  fs::path temporary;
  H5Handle file;
  bool committed = false;

  /// Creates every missing group along `path` (without modification times, for stable files).
  void ensure_group(const std::string& path) {
    if (path == "/") return;
    QuietHdf5Errors quiet;
    H5Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    H5Pset_obj_track_times(gcpl.get(), false);
    for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
      const std::string prefix = path.substr(0, slash);
      if (H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
        H5Handle group(H5Gcreate2(file.get(), prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                       H5Gclose);
        if (!group.valid()) fail_hdf5(target, "cannot create group '" + prefix + "'");
      }
      if (slash == std::string::npos) return;
    }
  }

  H5Handle object_for_attribute(std::string_view object) {
    const std::string path = detail::object_path(target, object);
    if (!detail::path_exists(file.get(), path)) ensure_group(path);
    return open_object(target, file.get(), path);
  }

  /// Schema attributes on the root, provenance attributes on /provenance (docs/artifacts.md).
  void write_provenance(const Provenance& provenance) {
    const fs::path& out = target;
    const hid_t f = file.get();
    detail::write_string_attribute(out, f, schema_attribute, provenance.schema_name);
    write_numeric_attribute(out, f, schema_version_attribute, ElementType::int64,
                            &provenance.schema_version);
    ensure_group(seeds_group);
    H5Handle group = open_object(out, f, provenance_group);
    detail::write_string_attribute(out, group.get(), "stage", provenance.stage);
    detail::write_string_attribute(out, group.get(), "params_toml", provenance.params_toml);
    detail::write_string_attribute(out, group.get(), "params_hash",
                                   sha256_hex(provenance.params_toml));
    detail::write_string_attribute(out, group.get(), "inputs", inputs_text(provenance.inputs));
    detail::write_string_attribute(out, group.get(), "code_version", provenance.code_version);
    detail::write_string_attribute(out, group.get(), created_attribute, now_utc_iso8601());
    H5Handle seeds = open_object(out, f, seeds_group);
    for (const auto& [name, seed] : provenance.seeds) {
      write_numeric_attribute(out, seeds.get(), name, ElementType::uint64, &seed);
    }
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
    ensure_group(parent.empty() ? "/" : parent);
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
  check_provenance(out, provenance);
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
    impl_->write_provenance(provenance);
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
    const std::string hash = ContentHasher(out).hash(impl_->file.get());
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

// ---------------------------------------------------------------------------------------------
// ArtifactReader

struct ArtifactReader::Impl {
  fs::path path;
  H5Handle file;
  RecordedProvenance provenance;
  mutable std::optional<std::string> hash;  ///< content hash, computed once (the file is read-only)

  const std::string& content_hash() const {
    if (!hash) hash = ContentHasher(path).hash(file.get());
    return *hash;
  }

  std::string required_string(hid_t object, const std::string& object_name,
                              const std::string& name) const {
    auto value = detail::read_string_attribute(path, object, object_name, name);
    if (!value)
      fail(path, "incomplete provenance: no attribute '" + name + "' on '" + object_name + "'");
    return *value;
  }

  void read_provenance() {
    const hid_t f = file.get();
    auto schema = detail::read_string_attribute(path, f, "/", schema_attribute);
    if (!schema) {
      fail(path,
           "not a fragsim artifact: the root group has no 'fragsim_schema' attribute "
           "(a foreign HDF5 file?)");
    }
    RecordedProvenance& p = provenance;
    p.schema_name = *schema;
    p.schema_version = read_numeric_attribute<std::int64_t>(path, f, "/", schema_version_attribute,
                                                            ElementType::int64);
    if (!detail::path_exists(f, provenance_group)) {
      fail(path, "incomplete provenance: no '/provenance' group");
    }
    H5Handle group = open_object(path, f, provenance_group);
    const hid_t g = group.get();
    p.stage = required_string(g, provenance_group, "stage");
    p.params_toml = required_string(g, provenance_group, "params_toml");
    p.params_hash = required_string(g, provenance_group, "params_hash");
    p.inputs = parse_inputs(path, required_string(g, provenance_group, "inputs"));
    p.code_version = required_string(g, provenance_group, "code_version");
    p.created_utc = required_string(g, provenance_group, created_attribute);
    const auto content =
        detail::read_string_attribute(path, g, provenance_group, content_hash_attribute);
    if (!content) fail(path, "incomplete artifact: no content hash (never committed)");
    p.content_hash = *content;
    if (detail::path_exists(f, seeds_group)) {
      H5Handle seeds = open_object(path, f, seeds_group);
      for (const auto& name : sorted_attribute_names(seeds.get())) {
        p.seeds[name] = read_numeric_attribute<std::uint64_t>(path, seeds.get(), seeds_group, name,
                                                              ElementType::uint64);
      }
    }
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
  impl->read_provenance();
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
