#include "fragsim/io/xdmf.hpp"

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <map>
#include <sstream>

#include "fragsim/io/hdf5_handles.hpp"
#include "fragsim/io/text_escape.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using detail::ElementType;

/// XDMF NumberType and Precision of an element type.
std::pair<std::string_view, int> xdmf_number_type(ElementType type) {
  switch (type) {
    case ElementType::float64:
      return {"Float", 8};
    case ElementType::int64:
      return {"Int", 8};
    case ElementType::int32:
      return {"Int", 4};
    case ElementType::uint8:
      return {"UChar", 1};
    case ElementType::uint64:
      return {"UInt", 8};
    case ElementType::other:
      break;
  }
  return {"", 0};
}

std::string_view attribute_type(hsize_t columns) {
  switch (columns) {
    case 1:
      return "Scalar";
    case 3:
      return "Vector";
    case 6:
      return "Tensor6";
    case 9:
      return "Tensor";
    default:
      return "Matrix";
  }
}

struct Dataset {
  std::string path;
  detail::DatasetInfo info;
  std::string file;  ///< as the sidecar names it
  [[nodiscard]] hsize_t rows() const { return info.dims.empty() ? 0 : info.dims[0]; }
  [[nodiscard]] hsize_t columns() const { return info.dims.size() == 2 ? info.dims[1] : 1; }
};

void data_item(std::ostringstream& xml, const std::string& indent, const Dataset& d) {
  const auto [number_type, precision] = xdmf_number_type(d.info.type);
  xml << indent << "<DataItem Dimensions=\"" << d.rows();
  if (d.info.dims.size() == 2) xml << " " << d.columns();
  xml << "\" NumberType=\"" << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">"
      << xml_escaped(d.file) << ":" << xml_escaped(d.path) << "</DataItem>\n";
}

/// The HDF5 files a sidecar references, opened once each.
class Sources {
 public:
  explicit Sources(const fs::path& artifact) : artifact_(artifact) {}
  Dataset inspect(const fs::path& file_or_empty, const std::string& name) {
    const fs::path& file = file_or_empty.empty() ? artifact_ : file_or_empty;
    auto it = open_.find(file.string());
    if (it == open_.end()) it = open_.emplace(file.string(), detail::open_hdf5_read_only(file)).first;
    Dataset d{detail::object_path(file, name), {}, reference_name(file_or_empty)};
    d.info = detail::dataset_info(file, it->second.get(), d.path);
    if (d.info.type == ElementType::other || d.info.dims.empty() || d.info.dims.size() > 2) {
      detail::fail(file, "dataset '" + d.path + "' of shape " + detail::shape_text(d.info.dims) +
                             " cannot be shown as a point field");
    }
    return d;
  }

 private:
  /// The file as the sidecar names it: the artifact by its file name, another file by its path
  /// relative to the sidecar's folder (absolute when there is none).
  std::string reference_name(const fs::path& external) const {
    if (external.empty()) return artifact_.filename().string();
    std::error_code ec;
    const fs::path folder = fs::absolute(artifact_, ec).parent_path();
    const fs::path rel = fs::relative(fs::absolute(external, ec), folder, ec);
    return (ec || rel.empty() ? fs::absolute(external, ec) : rel).generic_string();
  }
  fs::path artifact_;
  std::map<std::string, detail::H5Handle> open_;
};

/// One Uniform grid: `set`'s datasets in `file` (empty: the artifact), then `artifact_fields`.
void grid(std::ostringstream& xml, const std::string& indent, const fs::path& artifact, Sources& sources,
          const XdmfPointSet& set, const fs::path& file = {}, const std::vector<std::string>& artifact_fields = {}) {
  const Dataset positions = sources.inspect(file, set.positions);
  if (positions.info.type != ElementType::float64 || positions.info.dims.size() != 2 || positions.columns() != 3) {
    detail::fail(artifact, "XDMF sidecar: positions '" + positions.path + "' must be float64 " + "(N, 3), not " +
                               std::string(element_type_name(positions.info.type)) + " " +
                               detail::shape_text(positions.info.dims));
  }
  std::vector<Dataset> fields;
  for (const auto& name : set.fields) fields.push_back(sources.inspect(file, name));
  for (const auto& name : artifact_fields) fields.push_back(sources.inspect({}, name));
  for (const auto& field : fields)
    if (field.rows() != positions.rows()) {
      detail::fail(artifact, "XDMF sidecar: field '" + field.path + "' has " + std::to_string(field.rows()) +
                                 " rows, positions '" + positions.path + "' have " + std::to_string(positions.rows()));
    }
  if (positions.rows() == 0) return;

  xml << indent << "<Grid Name=\"" << xml_escaped(set.name) << "\" GridType=\"Uniform\">\n";
  if (set.time_s) {
    char time[40];  // shortest text that reads back as the same double
    xml << indent << "  <Time Value=\""
        << std::string_view(time, std::to_chars(time, time + sizeof time, *set.time_s).ptr) << "\"/>\n";
  }
  xml << indent << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << positions.rows()
      << "\" NodesPerElement=\"1\"/>\n";
  xml << indent << "  <Geometry GeometryType=\"XYZ\">\n";
  data_item(xml, indent + "    ", positions);
  xml << indent << "  </Geometry>\n";
  for (const auto& field : fields) {
    const std::string field_name = field.path.substr(field.path.rfind('/') + 1);
    xml << indent << "  <Attribute Name=\"" << xml_escaped(field_name) << "\" AttributeType=\""
        << attribute_type(field.columns()) << "\" Center=\"Node\">\n";
    data_item(xml, indent + "    ", field);
    xml << indent << "  </Attribute>\n";
  }
  xml << indent << "</Grid>\n";
}

}  // namespace

fs::path write_xdmf_sidecar(const fs::path& artifact, const std::vector<XdmfPointSet>& point_sets) {
  std::size_t with_time = 0;
  for (const auto& set : point_sets) with_time += set.time_s.has_value() ? 1 : 0;
  if (with_time != 0 && with_time != point_sets.size()) {
    detail::fail(artifact, "XDMF sidecar: give a time to every point set or to none");
  }
  if (with_time == 0) return write_xdmf_sidecar(artifact, point_sets, {});
  return write_xdmf_sidecar(artifact, {}, {{artifact.stem().string(), point_sets, {}, {}}});
}

fs::path write_xdmf_sidecar(const fs::path& artifact, const std::vector<XdmfPointSet>& static_sets,
                            const std::vector<XdmfTimeSeries>& series) {
  for (const auto& set : static_sets)
    if (set.time_s) detail::fail(artifact, "XDMF sidecar: static point set '" + set.name + "' has a time");
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.steps.size(); ++k)
      if (!s.steps[k].time_s || (k > 0 && !(*s.steps[k].time_s >= *s.steps[k - 1].time_s)))
        detail::fail(artifact, "XDMF sidecar: series '" + s.name + "' needs a time per step, ascending");
  Sources sources(artifact);

  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n  <Domain>\n";
  for (const auto& set : static_sets) grid(xml, "    ", artifact, sources, set);
  for (const auto& s : series) {
    std::ostringstream steps;
    for (const auto& set : s.steps) grid(steps, "      ", artifact, sources, set, s.steps_file, s.artifact_fields);
    if (steps.str().empty()) continue;
    xml << "    <Grid Name=\"" << xml_escaped(s.name) << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
        << steps.str() << "    </Grid>\n";
  }
  xml << "  </Domain>\n</Xdmf>\n";

  fs::path sidecar = artifact;
  sidecar.replace_extension(".xmf");
  fs::path temporary = sidecar;
  temporary += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << xml.str();
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      detail::fail(sidecar, "cannot write the XDMF sidecar");
    }
  }
  std::error_code ec;
  fs::rename(temporary, sidecar, ec);
  if (ec) {
    fs::remove(temporary, ec);
    detail::fail(sidecar, "cannot rename the XDMF sidecar into place");
  }
  return sidecar;
}

}  // namespace fragsim::io
