// Private to fragsim_io: a thin RAII layer over the HDF5 C API and the checks that artifact.cpp
// and xdmf.cpp share. Not installed, not included by any public header.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fragsim::io::detail {

namespace fs = std::filesystem;

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  H5Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~H5Handle() { close(); }
  H5Handle(H5Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
  H5Handle& operator=(H5Handle&& other) noexcept {
    if (this != &other) {
      close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      close_ = other.close_;
    }
    return *this;
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;

  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }
  /// Closes now; returns the close call's status (0 when there was nothing to close).
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && close_ != nullptr) status = close_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

/// Stops HDF5 from printing its error stack to stderr while in scope (our exceptions carry the
/// useful part of it); restores the previous handler afterwards.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

/// The innermost messages of HDF5's current error stack ("" if empty). Call right after a failure.
std::string hdf5_error_text();

/// Throws ArtifactError("<file>: <what>").
[[noreturn]] void fail(const fs::path& file, const std::string& what);
/// As fail(), with HDF5's own explanation appended.
[[noreturn]] void fail_hdf5(const fs::path& file, const std::string& what);

/// Opens an existing file read-only after checking that it exists, is HDF5 and is complete.
H5Handle open_hdf5_read_only(const fs::path& file);

/// Element types an artifact dataset or numeric attribute may have.
enum class ElementType { float64, int64, int32, uint8, uint64, other };
ElementType element_type(hid_t type);
std::string_view element_type_name(ElementType type);
hid_t native_type(ElementType type);
hid_t file_type(ElementType type);  ///< little-endian storage type
std::size_t element_size(ElementType type);

template <class T>
constexpr ElementType element_type_of();
template <>
constexpr ElementType element_type_of<double>() {
  return ElementType::float64;
}
template <>
constexpr ElementType element_type_of<std::int64_t>() {
  return ElementType::int64;
}
template <>
constexpr ElementType element_type_of<std::int32_t>() {
  return ElementType::int32;
}
template <>
constexpr ElementType element_type_of<std::uint8_t>() {
  return ElementType::uint8;
}

/// Normalises "a/b" or "/a/b" to "/a/b"; "" and "/" give "/". Rejects empty segments, "." and "..".
std::string object_path(const fs::path& file, std::string_view path);
/// True if every link along `path` exists (H5Lexists alone fails on a missing parent).
bool path_exists(hid_t file, const std::string& path);

struct DatasetInfo {
  ElementType type = ElementType::other;
  std::vector<hsize_t> dims;
};
/// Type and dimensions of dataset `path`; fails naming file and dataset.
DatasetInfo dataset_info(const fs::path& file, hid_t file_id, const std::string& path);
/// "(10, 3)".
std::string shape_text(const std::vector<hsize_t>& dims);

/// Scalar string attribute (fixed or variable length), nullopt if absent; fails on another type.
std::optional<std::string> read_string_attribute(const fs::path& file, hid_t object,
                                                 const std::string& object_name,
                                                 const std::string& name);
/// Scalar UTF-8 variable-length string attribute, replacing any attribute of that name.
void write_string_attribute(const fs::path& file, hid_t object, const std::string& name,
                            std::string_view value);

}  // namespace fragsim::io::detail
