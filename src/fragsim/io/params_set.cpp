// ParamSet: base files loaded as sections, scale files and single values overriding keys that
// exist, and the checks that name file and key.
#include <fstream>
#include <sstream>

#include "fragsim/io/params_internal.hpp"

namespace fragsim::io {

using namespace detail;

namespace {

std::string read_text_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ParamError(file.string() + ": cannot open parameter file (" +
                     (fs::exists(file) ? "not readable" : "no such file") + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string source_line(const std::string& text, std::size_t line) {
  std::istringstream in(text);
  std::string current;
  for (std::size_t k = 1; std::getline(in, current); ++k) {
    if (k == line) return current;
  }
  return {};
}

toml::table parse_toml_file(const fs::path& file) {
  const std::string text = read_text_file(file);
  try {
    return toml::parse(text, file.string());
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    std::ostringstream message;
    message << file.string() << ":" << begin.line << ":" << begin.column
            << ": TOML syntax error: " << error.description() << "\n  " << begin.line << " | "
            << source_line(text, begin.line);
    throw ParamError(message.str());
  }
}

}  // namespace

void ParamSet::Impl::merge(toml::table& base, const toml::table& over, KeyPath& path, const fs::path& file) {
  const fs::path& base_file = section_files.find(path.front())->second;
  for (const auto& [key, value] : over) {
    path.emplace_back(key.str());
    const std::string full = join(path);
    const std::string in_base = join(path, 1);
    toml::node* target = base.get(key.str());
    if (target == nullptr) {
      throw ParamError(file.string() + ": key '" + full + "': overrides nothing, " +
                       base_file.string() + " has no key '" + in_base + "'");
    }
    if (target->is_table() != value.is_table()) {
      throw ParamError(file.string() + ": key '" + full + "': expected " +
                       (target->is_table() ? "a table" : "a value, not a table") + " as in " +
                       base_file.string());
    }
    if (value.is_table()) {
      merge(*target->as_table(), *value.as_table(), path, file);
    } else {
      insert_copy(base, std::string(key.str()), value);
      origins[full] = Origin{file, full};
    }
    path.pop_back();
  }
}

ParamSet::ParamSet() : impl_(std::make_unique<Impl>()) {}
ParamSet::~ParamSet() = default;
ParamSet::ParamSet(ParamSet&&) noexcept = default;
ParamSet& ParamSet::operator=(ParamSet&&) noexcept = default;

void ParamSet::add_file(const fs::path& file, std::string section) {
  if (section.empty()) section = file.stem().string();
  if (!is_bare_key(section)) {
    throw ParamError(file.string() + ": '" + section +
                     "' cannot name a parameter section (letters, digits, '_' and '-' only)");
  }
  if (const auto it = impl_->section_files.find(section); it != impl_->section_files.end()) {
    throw ParamError(file.string() + ": section '" + section + "' is already loaded from " +
                     it->second.string());
  }
  toml::table table = parse_toml_file(file);
  KeyPath path;
  for_each_leaf(table, path, [&](const KeyPath& p, const toml::node&) {
    impl_->origins[section + "." + join(p)] = Origin{file, join(p)};
  });
  impl_->section_files.emplace(section, file);
  impl_->root.insert_or_assign(section, std::move(table));
}

void ParamSet::apply_overrides(const fs::path& file, OverrideScope scope) {
  const toml::table overrides = parse_toml_file(file);
  for (const auto& [key, value] : overrides) {
    const std::string section(key.str());
    if (!value.is_table()) {
      throw ParamError(file.string() + ": key '" + section +
                       "': expected a table named after a parameter section (loaded: " +
                       impl_->loaded_sections() + "), got " + format_node(value));
    }
    if (!impl_->section_files.contains(section)) {
      // A stage loads only the base files it reads; a section of another base file (one that
      // exists next to them) is skipped, but a section no base file provides is a typo.
      bool is_other_base_file = false;
      for (const auto& [loaded, base] : impl_->section_files)
        if (fs::exists(fs::path(base).parent_path() / (section + ".toml"))) is_other_base_file = true;
      if (scope == OverrideScope::loaded_sections && is_other_base_file) continue;
      throw ParamError(file.string() + ": key '" + section + "': no parameter section '" + section +
                       "' is loaded (loaded: " + impl_->loaded_sections() + ")");
    }
    KeyPath path{section};
    impl_->merge(*impl_->root.get(section)->as_table(), *value.as_table(), path, file);
  }
}

void ParamSet::override_value(std::string_view dotted_key, std::string_view toml_value, std::string_view source) {
  const std::vector<std::string> path_keys = split_key(dotted_key);
  if (path_keys.size() < 2)
    throw ParamError(std::string(source) + ": '" + std::string(dotted_key) + "' names no key of a section");
  if (!impl_->section_files.contains(path_keys.front()))
    throw ParamError(std::string(source) + ": key '" + std::string(dotted_key) + "': no parameter section '" +
                     path_keys.front() + "' is loaded (loaded: " + impl_->loaded_sections() + ")");
  toml::table parsed;
  try {
    parsed = toml::parse("value = " + std::string(toml_value));
  } catch (const toml::parse_error& e) {
    throw ParamError(std::string(source) + ": '" + std::string(toml_value) + "' is no TOML value for key '" +
                     std::string(dotted_key) + "'");
  }
  toml::table over;
  toml::table* level = &over;
  for (std::size_t k = 1; k + 1 < path_keys.size(); ++k) {
    level->insert_or_assign(path_keys[k], toml::table{});
    level = level->get(path_keys[k])->as_table();
  }
  insert_copy(*level, path_keys.back(), *parsed.get("value"));
  KeyPath path{path_keys.front()};
  impl_->merge(*impl_->root.get(path_keys.front())->as_table(), over, path, fs::path(std::string(source)));
}

std::vector<std::string> ParamSet::sections() const {
  std::vector<std::string> out;
  for (const auto& [section, file] : impl_->section_files) out.push_back(section);
  return out;
}

std::string ParamSet::canonical_text() const { return canonical_text_of(impl_->root); }

std::string ParamSet::canonical_text(const std::vector<std::string>& scope) const {
  return canonical_text_of(impl_->root, scope);
}

void ParamSet::refuse_keys_outside(const std::vector<std::string>& scopes) const {
  std::string problems;
  for (const auto& [key, where] : impl_->origins) {
    if (key_in_scope(key, scopes)) continue;
    if (!problems.empty()) problems += '\n';
    problems += where.file.string() + ": unknown key '" + where.key + "' (no stage reads it)";
  }
  if (!problems.empty()) throw ParamError(problems);
}

ParamSet load_params(const std::vector<fs::path>& base_files,
                     const std::optional<fs::path>& scale_file, OverrideScope scope) {
  ParamSet params;
  for (const auto& file : base_files) params.add_file(file);
  if (scale_file) params.apply_overrides(*scale_file, scope);
  return params;
}

}  // namespace fragsim::io
