// Provenance of an artifact (docs/artifacts.md): its checks, the schema attributes on the root and
// the provenance attributes on /provenance, written and read back.
#include <algorithm>
#include <ctime>
#include <sstream>

#include "fragsim/io/artifact_internal.hpp"
#include "fragsim/io/hash.hpp"

namespace fragsim::io::detail {

namespace {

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

std::string required_string(const fs::path& path, hid_t object, const std::string& object_name,
                            const std::string& name) {
  auto value = detail::read_string_attribute(path, object, object_name, name);
  if (!value)
    fail(path, "incomplete provenance: no attribute '" + name + "' on '" + object_name + "'");
  return *value;
}

}  // namespace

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

void write_provenance(const fs::path& out, hid_t f, const Provenance& provenance) {
  detail::write_string_attribute(out, f, schema_attribute, provenance.schema_name);
  write_numeric_attribute(out, f, schema_version_attribute, ElementType::int64,
                          &provenance.schema_version);
  ensure_group(out, f, seeds_group);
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

RecordedProvenance read_provenance(const fs::path& path, hid_t f) {
  auto schema = detail::read_string_attribute(path, f, "/", schema_attribute);
  if (!schema) {
    fail(path,
         "not a fragsim artifact: the root group has no 'fragsim_schema' attribute "
         "(a foreign HDF5 file?)");
  }
  RecordedProvenance p;
  p.schema_name = *schema;
  p.schema_version = read_numeric_attribute<std::int64_t>(path, f, "/", schema_version_attribute,
                                                          ElementType::int64);
  if (!detail::path_exists(f, provenance_group)) {
    fail(path, "incomplete provenance: no '/provenance' group");
  }
  H5Handle group = open_object(path, f, provenance_group);
  const hid_t g = group.get();
  p.stage = required_string(path, g, provenance_group, "stage");
  p.params_toml = required_string(path, g, provenance_group, "params_toml");
  p.params_hash = required_string(path, g, provenance_group, "params_hash");
  p.inputs = parse_inputs(path, required_string(path, g, provenance_group, "inputs"));
  p.code_version = required_string(path, g, provenance_group, "code_version");
  p.created_utc = required_string(path, g, provenance_group, created_attribute);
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
  return p;
}

}  // namespace fragsim::io::detail
