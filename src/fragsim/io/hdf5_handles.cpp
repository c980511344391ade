#include "fragsim/io/hdf5_handles.hpp"

#include <cstdint>

#include "fragsim/io/artifact.hpp"

namespace fragsim::io::detail {

namespace {
herr_t collect_error(unsigned depth, const H5E_error2_t* error, void* data) {
  auto& out = *static_cast<std::string*>(data);
  if (depth < 3 && error->desc != nullptr && error->desc[0] != '\0') {
    if (!out.empty()) out += "; ";
    out += error->desc;
  }
  return 0;
}
}  // namespace

std::string hdf5_error_text() {
  std::string out;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &out);  // innermost first
  return out;
}

void fail(const fs::path& file, const std::string& what) {
  throw ArtifactError(file.string() + ": " + what);
}

void fail_hdf5(const fs::path& file, const std::string& what) {
  const std::string detail = hdf5_error_text();
  fail(file, detail.empty() ? what : what + " (HDF5: " + detail + ")");
}

H5Handle open_hdf5_read_only(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such file");
  if (!fs::is_regular_file(file, ec)) fail(file, "not a regular file");
  const auto size = fs::file_size(file, ec);
  QuietHdf5Errors quiet;
  if (H5Fis_hdf5(file.c_str()) <= 0) {
    fail(file, size == 0 ? "empty file, not an HDF5 artifact"
                         : "not an HDF5 file (no HDF5 signature: a foreign file, or truncated "
                           "before its header)");
  }
  H5Handle handle(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!handle.valid()) fail_hdf5(file, "cannot open the HDF5 file: truncated or damaged");
  return handle;
}

ElementType element_type(hid_t type) {
  const H5T_class_t type_class = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (type_class == H5T_FLOAT && size == 8) return ElementType::float64;
  if (type_class == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    if (is_signed && size == 8) return ElementType::int64;
    if (is_signed && size == 4) return ElementType::int32;
    if (!is_signed && size == 1) return ElementType::uint8;
    if (!is_signed && size == 8) return ElementType::uint64;
  }
  return ElementType::other;
}

namespace {
/// One element type's name in messages, its in-memory and its little-endian storage HDF5 type, and
/// its size in bytes: the one table the four lookups below read.
struct ElementTypeInfo {
  std::string_view name;
  hid_t native;
  hid_t file;
  std::size_t size;
};

ElementTypeInfo element_type_info(ElementType type) {
  switch (type) {
    case ElementType::float64:
      return {"float64", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 8};
    case ElementType::int64:
      return {"int64", H5T_NATIVE_INT64, H5T_STD_I64LE, 8};
    case ElementType::int32:
      return {"int32", H5T_NATIVE_INT32, H5T_STD_I32LE, 4};
    case ElementType::uint8:
      return {"uint8", H5T_NATIVE_UINT8, H5T_STD_U8LE, 1};
    case ElementType::uint64:
      return {"uint64", H5T_NATIVE_UINT64, H5T_STD_U64LE, 8};
    case ElementType::other:
      break;
  }
  return {"an unsupported type", H5I_INVALID_HID, H5I_INVALID_HID, 0};
}
}  // namespace

std::string_view element_type_name(ElementType type) { return element_type_info(type).name; }
hid_t native_type(ElementType type) { return element_type_info(type).native; }
hid_t file_type(ElementType type) { return element_type_info(type).file; }
std::size_t element_size(ElementType type) { return element_type_info(type).size; }

std::string object_path(const fs::path& file, std::string_view path) {
  std::string out;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = std::min(path.find('/', start), path.size());
    const std::string_view segment = path.substr(start, slash - start);
    const bool leading = start == 0 && slash == 0;
    const bool trailing = slash == path.size() && segment.empty();
    if (!leading && !trailing) {
      if (segment.empty() || segment == "." || segment == "..") {
        fail(file, "invalid object path '" + std::string(path) + "'");
      }
      out += '/';
      out.append(segment);
    }
    start = slash + 1;
  }
  return out.empty() ? "/" : out;
}

bool path_exists(hid_t file, const std::string& path) {
  if (path == "/") return true;
  QuietHdf5Errors quiet;
  for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
  }
}

DatasetInfo dataset_info(const fs::path& file, hid_t file_id, const std::string& path) {
  if (!path_exists(file_id, path)) fail(file, "no dataset '" + path + "'");
  QuietHdf5Errors quiet;
  H5Handle dataset(H5Dopen2(file_id, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) fail_hdf5(file, "'" + path + "' is not a readable dataset");
  H5Handle type(H5Dget_type(dataset.get()), H5Tclose);
  H5Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (!type.valid() || rank < 0) fail_hdf5(file, "cannot inspect dataset '" + path + "'");
  DatasetInfo info;
  info.type = element_type(type.get());
  info.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), info.dims.data(), nullptr);
  return info;
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string out = "(";
  for (std::size_t k = 0; k < dims.size(); ++k) {
    out += (k == 0 ? "" : ", ") + std::to_string(dims[k]);
  }
  return out + ")";
}

std::optional<std::string> read_string_attribute(const fs::path& file, hid_t object,
                                                 const std::string& object_name,
                                                 const std::string& name) {
  QuietHdf5Errors quiet;
  if (H5Aexists(object, name.c_str()) <= 0) return std::nullopt;
  const std::string where = "attribute '" + name + "' of '" + object_name + "'";
  H5Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  H5Handle type(H5Aget_type(attribute.get()), H5Tclose);
  H5Handle space(H5Aget_space(attribute.get()), H5Sclose);
  if (!type.valid() || !space.valid()) fail_hdf5(file, "cannot read " + where);
  if (H5Tget_class(type.get()) != H5T_STRING ||
      H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
    fail(file, where + " is not a scalar string");
  }
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Handle memory_type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory_type.get(), H5T_VARIABLE);
    H5Tset_cset(memory_type.get(), H5Tget_cset(type.get()));
    char* text = nullptr;
    if (H5Aread(attribute.get(), memory_type.get(), &text) < 0)
      fail_hdf5(file, "cannot read " + where);
    std::string value = text != nullptr ? std::string(text) : std::string();
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string buffer(size, '\0');
  if (H5Aread(attribute.get(), type.get(), buffer.data()) < 0)
    fail_hdf5(file, "cannot read " + where);
  buffer.resize(buffer.find('\0') == std::string::npos ? size : buffer.find('\0'));
  return buffer;
}

void write_string_attribute(const fs::path& file, hid_t object, const std::string& name,
                            std::string_view value) {
  QuietHdf5Errors quiet;
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attribute(
      H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  const std::string text(value);
  const char* pointer = text.c_str();
  if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), &pointer) < 0) {
    fail_hdf5(file, "cannot write attribute '" + name + "'");
  }
}

}  // namespace fragsim::io::detail
