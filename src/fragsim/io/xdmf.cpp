#include "fragsim/io/xdmf.hpp"

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "fragsim/io/hdf5_handles.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using detail::ElementType;

std::string xml_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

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
  [[nodiscard]] hsize_t rows() const { return info.dims.empty() ? 0 : info.dims[0]; }
  [[nodiscard]] hsize_t columns() const { return info.dims.size() == 2 ? info.dims[1] : 1; }
};

void data_item(std::ostringstream& xml, const std::string& indent, const Dataset& d,
               const std::string& h5_name) {
  const auto [number_type, precision] = xdmf_number_type(d.info.type);
  xml << indent << "<DataItem Dimensions=\"" << d.rows();
  if (d.info.dims.size() == 2) xml << " " << d.columns();
  xml << "\" NumberType=\"" << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">"
      << xml_escape(h5_name) << ":" << xml_escape(d.path) << "</DataItem>\n";
}

}  // namespace

fs::path write_xdmf_sidecar(const fs::path& artifact, const std::vector<XdmfPointSet>& point_sets) {
  const detail::H5Handle file = detail::open_hdf5_read_only(artifact);
  const auto inspect = [&](const std::string& name) {
    Dataset d{detail::object_path(artifact, name), {}};
    d.info = detail::dataset_info(artifact, file.get(), d.path);
    if (d.info.type == ElementType::other || d.info.dims.empty() || d.info.dims.size() > 2) {
      detail::fail(artifact, "dataset '" + d.path + "' of shape " +
                                 detail::shape_text(d.info.dims) +
                                 " cannot be shown as a point field");
    }
    return d;
  };

  std::size_t with_time = 0;
  for (const auto& set : point_sets) with_time += set.time_s.has_value() ? 1 : 0;
  if (with_time != 0 && with_time != point_sets.size()) {
    detail::fail(artifact, "XDMF sidecar: give a time to every point set or to none");
  }
  const std::string h5_name = artifact.filename().string();

  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n  <Domain>\n";
  const bool temporal = with_time != 0;
  if (temporal) {
    xml << "    <Grid Name=\"" << xml_escape(artifact.stem().string())
        << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  }
  const std::string indent = temporal ? "      " : "    ";
  for (const auto& set : point_sets) {
    const Dataset positions = inspect(set.positions);
    if (positions.info.type != ElementType::float64 || positions.info.dims.size() != 2 ||
        positions.columns() != 3) {
      detail::fail(artifact, "XDMF sidecar: positions '" + positions.path + "' must be float64 " +
                                 "(N, 3), not " +
                                 std::string(element_type_name(positions.info.type)) + " " +
                                 detail::shape_text(positions.info.dims));
    }
    std::vector<Dataset> fields;
    for (const auto& name : set.fields) {
      fields.push_back(inspect(name));
      if (fields.back().rows() != positions.rows()) {
        detail::fail(artifact, "XDMF sidecar: field '" + fields.back().path + "' has " +
                                   std::to_string(fields.back().rows()) + " rows, positions '" +
                                   positions.path + "' have " + std::to_string(positions.rows()));
      }
    }
    if (positions.rows() == 0) continue;

    xml << indent << "<Grid Name=\"" << xml_escape(set.name) << "\" GridType=\"Uniform\">\n";
    if (set.time_s) {
      char time[40];  // shortest text that reads back as the same double
      xml << indent << "  <Time Value=\""
          << std::string_view(time, std::to_chars(time, time + sizeof time, *set.time_s).ptr)
          << "\"/>\n";
    }
    xml << indent << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\""
        << positions.rows() << "\" NodesPerElement=\"1\"/>\n";
    xml << indent << "  <Geometry GeometryType=\"XYZ\">\n";
    data_item(xml, indent + "    ", positions, h5_name);
    xml << indent << "  </Geometry>\n";
    for (const auto& field : fields) {
      const std::string field_name = field.path.substr(field.path.rfind('/') + 1);
      xml << indent << "  <Attribute Name=\"" << xml_escape(field_name) << "\" AttributeType=\""
          << attribute_type(field.columns()) << "\" Center=\"Node\">\n";
      data_item(xml, indent + "    ", field, h5_name);
      xml << indent << "  </Attribute>\n";
    }
    xml << indent << "</Grid>\n";
  }
  if (temporal) xml << "    </Grid>\n";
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
