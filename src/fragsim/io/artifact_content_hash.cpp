// The content hash of an artifact (docs/artifacts.md, "Hashes"): SHA-256 of every group, dataset
// and attribute in name order, each field length-prefixed.
#include <algorithm>
#include <bit>
#include <functional>

#include "fragsim/io/artifact_internal.hpp"
#include "fragsim/io/hash.hpp"

namespace fragsim::io::detail {

namespace {

// Hashes feed raw little-endian bytes; the pipeline targets x86-64.
static_assert(std::endian::native == std::endian::little, "content hashes assume little endian");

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

std::string content_hash(const fs::path& file, hid_t file_id) { return ContentHasher(file).hash(file_id); }

}  // namespace fragsim::io::detail
