#include "fragsim/io/params.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "fragsim/io/hash.hpp"

namespace fragsim::io {

namespace {

namespace fs = std::filesystem;
using KeyPath = std::vector<std::string>;

std::string join(const KeyPath& path, std::size_t first = 0) {
  std::string out;
  for (std::size_t k = first; k < path.size(); ++k) {
    if (!out.empty()) out += '.';
    out += path[k];
  }
  return out;
}

KeyPath split_key(std::string_view key) {
  KeyPath out;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    out.emplace_back(key.substr(start, dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return out;
}

bool is_bare_key(std::string_view key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string quote_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string toml_key(std::string_view segment) {
  return is_bare_key(segment) ? std::string(segment) : quote_string(segment);
}

/// Shortest text that reads back as the same double, always recognisable as a TOML float.
std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, result.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string format_node(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return quote_string(node.as_string()->get());
    case toml::node_type::integer:
      return std::to_string(node.as_integer()->get());
    case toml::node_type::floating_point:
      return format_double(node.as_floating_point()->get());
    case toml::node_type::boolean:
      return node.as_boolean()->get() ? "true" : "false";
    case toml::node_type::array: {
      std::string out = "[";
      for (const auto& element : *node.as_array()) {
        if (out.size() > 1) out += ", ";
        out += format_node(element);
      }
      return out + "]";
    }
    case toml::node_type::table: {
      const auto& table = *node.as_table();
      if (table.empty()) return "{}";
      std::string out = "{ ";
      bool first = true;
      for (const auto& [key, value] : table) {
        if (!first) out += ", ";
        first = false;
        out += toml_key(key.str()) + " = " + format_node(value);
      }
      return out + " }";
    }
    default: {  // dates and times: toml++ prints them in TOML syntax
      std::ostringstream os;
      node.visit([&](const auto& concrete) { os << concrete; });
      return os.str();
    }
  }
}

/// Calls fn(path, node) for every value that is not a non-empty table, in key order.
void for_each_leaf(const toml::table& table, KeyPath& path,
                   const std::function<void(const KeyPath&, const toml::node&)>& fn) {
  for (const auto& [key, value] : table) {
    path.emplace_back(key.str());
    const auto* sub = value.as_table();
    if (sub != nullptr && !sub->empty()) {
      for_each_leaf(*sub, path, fn);
    } else {
      fn(path, value);
    }
    path.pop_back();
  }
}

/// Whether dotted `key` is one of the prefixes in `scope` or below one (all keys when empty).
bool key_in_scope(std::string_view key, const std::vector<std::string>& scope) {
  if (scope.empty()) return true;
  return std::any_of(scope.begin(), scope.end(), [&](const std::string& prefix) {
    return key == prefix ||
           (key.size() > prefix.size() && key.starts_with(prefix) && key[prefix.size()] == '.');
  });
}

std::string canonical_text_of(const toml::table& root, const std::vector<std::string>& scope = {}) {
  std::map<std::string, std::string> lines;  // sorted by full canonical key
  KeyPath path;
  for_each_leaf(root, path, [&](const KeyPath& p, const toml::node& value) {
    std::string key, plain_key;
    for (const auto& segment : p) {
      if (!key.empty()) key += '.', plain_key += '.';
      key += toml_key(segment);
      plain_key += segment;
    }
    if (key_in_scope(plain_key, scope)) lines[key] = format_node(value);
  });
  std::string out;
  for (const auto& [key, value] : lines) out += key + " = " + value + "\n";
  return out;
}

/// Inserts a copy of `node` (any concrete TOML type) into `table` under `key`.
void insert_copy(toml::table& table, const std::string& key, const toml::node& node) {
  node.visit([&](const auto& concrete) { table.insert_or_assign(key, concrete); });
}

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

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Range

bool Range::contains(double v) const {
  if (lower && (lower_inclusive ? v < *lower : v <= *lower)) return false;
  if (upper && (upper_inclusive ? v > *upper : v >= *upper)) return false;
  return true;
}

std::string Range::describe() const {
  const auto text = [](double v) {  // shortest form, "0" rather than "0.0"
    char buf[40];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  };
  if (lower && upper) {
    return "in " + std::string(lower_inclusive ? "[" : "(") + text(*lower) + ", " + text(*upper) +
           (upper_inclusive ? "]" : ")");
  }
  if (lower) return (lower_inclusive ? ">= " : "> ") + text(*lower);
  if (upper) return (upper_inclusive ? "<= " : "< ") + text(*upper);
  return {};
}

namespace {
std::string with_range(std::string what, const Range& range) {
  return range.unbounded() ? what : what + " " + range.describe();
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// ParamSet

namespace {
struct Origin {
  fs::path file;
  std::string key;  ///< the key as written in that file
};
}  // namespace

struct ParamSet::Impl {
  toml::table root;                                            ///< section -> its table
  std::map<std::string, fs::path, std::less<>> section_files;  ///< section -> base file
  std::map<std::string, Origin, std::less<>> origins;          ///< full leaf key -> origin

  std::string loaded_sections() const {
    std::string out;
    for (const auto& [section, file] : section_files) out += (out.empty() ? "" : ", ") + section;
    return out.empty() ? "none" : out;
  }

  void merge(toml::table& base, const toml::table& over, KeyPath& path, const fs::path& file) {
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
};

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
    problems += (problems.empty() ? "" : "\n") + where.file.string() + ": unknown key '" + where.key +
                "' (no stage reads it)";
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

// ---------------------------------------------------------------------------------------------
// ParamReader

struct ParamReader::Impl {
  const ParamSet::Impl& set;
  std::vector<std::string> scope;
  std::set<std::string, std::less<>> read_keys;
  toml::table resolved;
  bool finished = false;

  bool in_scope(std::string_view key) const { return key_in_scope(key, scope); }

  /// The node at `key`, nullptr if absent. Marks the key as read.
  const toml::node* lookup(std::string_view key) {
    if (!in_scope(key)) {
      throw std::logic_error("ParamReader: key '" + std::string(key) + "' is outside its scope");
    }
    if (finished) throw std::logic_error("ParamReader: read after finish()");
    read_keys.emplace(key);
    const toml::node* node = &static_cast<const toml::node&>(set.root);
    for (const auto& segment : split_key(key)) {
      const auto* table = node->as_table();
      node = table != nullptr ? table->get(segment) : nullptr;
      if (node == nullptr) return nullptr;
    }
    return node;
  }

  /// File and in-file key to name in a message about `key`.
  Origin origin(std::string_view key_with_index) const {
    // "a.b[2]": the element comes from wherever the array does.
    const std::string_view key = key_with_index.substr(0, key_with_index.find('['));
    if (const auto it = set.origins.find(key); it != set.origins.end()) {
      Origin o = it->second;
      o.key += std::string(key_with_index.substr(key.size()));
      return o;
    }
    const KeyPath path = split_key(key);
    const auto file = set.section_files.find(path.front());
    if (file == set.section_files.end()) {
      return Origin{"(no file loaded for section '" + path.front() + "')", std::string(key)};
    }
    return Origin{file->second, join(path, 1)};
  }

  [[noreturn]] void fail(std::string_view key, const std::string& expected,
                         const std::string& got) const {
    const Origin where = origin(key);
    throw ParamError(where.file.string() + ": key '" + where.key + "': expected " + expected +
                     ", got " + got);
  }

  [[noreturn]] void missing(std::string_view key, const std::string& expected) const {
    const Origin where = origin(key);
    throw ParamError(where.file.string() + ": missing key '" + where.key + "': expected " +
                     expected);
  }

  template <class V>
  void record(std::string_view key, V value) {
    const KeyPath path = split_key(key);
    toml::table* table = &resolved;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      auto* child = table->get(path[k]);
      if (child == nullptr) child = &table->insert_or_assign(path[k], toml::table{}).first->second;
      table = child->as_table();
    }
    table->insert_or_assign(path.back(), std::move(value));
  }

  double number_at(std::string_view key, const toml::node& node, const Range& range,
                   const std::string& expected) const {
    double value = 0.0;
    if (const auto* f = node.as_floating_point()) {
      value = f->get();
    } else if (const auto* i = node.as_integer()) {
      value = static_cast<double>(i->get());
    } else {
      fail(key, expected, describe(node));
    }
    if (!std::isfinite(value)) fail(key, with_range("a finite number", range), describe(node));
    if (!range.contains(value)) fail(key, expected, describe(node));
    return value;
  }

  std::int64_t integer_at(std::string_view key, const toml::node& node, const Range& range,
                          const std::string& expected) const {
    const auto* i = node.as_integer();
    if (i == nullptr) fail(key, expected, describe(node));
    if (!range.contains(static_cast<double>(i->get()))) fail(key, expected, describe(node));
    return i->get();
  }

  static std::string describe(const toml::node& node) {
    switch (node.type()) {
      case toml::node_type::table:
        return "a table";
      case toml::node_type::array:
        return format_node(node) + " (an array)";
      case toml::node_type::string:
        return format_node(node) + " (a string)";
      case toml::node_type::boolean:
        return format_node(node) + " (a boolean)";
      case toml::node_type::integer:
      case toml::node_type::floating_point:
        return format_node(node);
      default:
        return format_node(node) + " (a date/time)";
    }
  }

  template <class T>
  static std::string expectation(const Range& range) {
    if constexpr (std::is_same_v<T, double>) {
      return with_range("a number", range);
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      return with_range("an integer", range);
    } else if constexpr (std::is_same_v<T, bool>) {
      return "true or false";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return "a string";
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      return with_range("an array of numbers", range);
    } else {
      static_assert(std::is_same_v<T, std::vector<std::int64_t>>);
      return with_range("an array of integers", range);
    }
  }

  template <class T>
  T convert(std::string_view key, const toml::node& node, const Range& range) const {
    const std::string expected = expectation<T>(range);
    if constexpr (std::is_same_v<T, double>) {
      return number_at(key, node, range, expected);
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      return integer_at(key, node, range, expected);
    } else if constexpr (std::is_same_v<T, bool>) {
      const auto* b = node.as_boolean();
      if (b == nullptr) fail(key, expected, describe(node));
      return b->get();
    } else if constexpr (std::is_same_v<T, std::string>) {
      const auto* s = node.as_string();
      if (s == nullptr) fail(key, expected, describe(node));
      return s->get();
    } else {
      const auto* array = node.as_array();
      if (array == nullptr) fail(key, expected, describe(node));
      using Element = typename T::value_type;
      const std::string element_expected = expectation<Element>(range);
      T out;
      for (std::size_t k = 0; k < array->size(); ++k) {
        const std::string element_key = std::string(key) + "[" + std::to_string(k) + "]";
        const toml::node& element = *array->get(k);
        if constexpr (std::is_same_v<Element, double>) {
          out.push_back(number_at(element_key, element, range, element_expected));
        } else {
          out.push_back(integer_at(element_key, element, range, element_expected));
        }
      }
      return out;
    }
  }

  template <class T>
  void record_value(std::string_view key, const T& value) {
    if constexpr (std::is_same_v<T, std::vector<double>> ||
                  std::is_same_v<T, std::vector<std::int64_t>>) {
      toml::array array;
      for (const auto& v : value) array.push_back(v);
      record(key, std::move(array));
    } else {
      record(key, value);
    }
  }

  /// For a key that is unknown to the stage: the nearest key it did read, if any is close.
  std::string suggestion(const std::string& unknown) const {
    std::string best;
    std::size_t best_distance = 4;  // suggest only near misses
    for (const auto& known : read_keys) {
      const std::size_t d = edit_distance(unknown, known);
      if (d < best_distance && known != unknown) {
        best_distance = d;
        best = known;
      }
    }
    return best;
  }
};

ParamReader::ParamReader(const ParamSet& params, std::vector<std::string> scope)
    : impl_(std::make_unique<Impl>(Impl{*params.impl_, std::move(scope), {}, {}, false})) {
  for (const auto& prefix : impl_->scope) {
    const std::string section = split_key(prefix).front();
    if (!impl_->set.section_files.contains(section)) {
      throw ParamError("missing parameter section '" + section +
                       "': no file was loaded for it (loaded: " + impl_->set.loaded_sections() +
                       ")");
    }
  }
}

ParamReader::~ParamReader() = default;
ParamReader::ParamReader(ParamReader&&) noexcept = default;
ParamReader& ParamReader::operator=(ParamReader&&) noexcept = default;

template <ParamValue T>
T ParamReader::require(std::string_view key, Range range) {
  const toml::node* node = impl_->lookup(key);
  if (node == nullptr) impl_->missing(key, Impl::expectation<T>(range));
  T value = impl_->convert<T>(key, *node, range);
  impl_->record_value(key, value);
  return value;
}

template <ParamValue T>
T ParamReader::optional(std::string_view key, T fallback, Range range) {
  const toml::node* node = impl_->lookup(key);
  T value = node != nullptr ? impl_->convert<T>(key, *node, range) : std::move(fallback);
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::int64_t>) {
    if (node == nullptr && (!range.contains(static_cast<double>(value)) ||
                            !std::isfinite(static_cast<double>(value)))) {
      throw std::logic_error("ParamReader: default of '" + std::string(key) + "' is out of range");
    }
  }
  impl_->record_value(key, value);
  return value;
}

std::string ParamReader::choice_among(std::string_view key,
                                      const std::vector<std::string_view>& allowed) {
  std::string expected = "one of";
  for (std::size_t k = 0; k < allowed.size(); ++k) {
    expected += (k == 0 ? " " : ", ") + quote_string(allowed[k]);
  }
  const toml::node* node = impl_->lookup(key);
  if (node == nullptr) impl_->missing(key, expected);
  const auto* s = node->as_string();
  if (s == nullptr || std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end()) {
    impl_->fail(key, expected, Impl::describe(*node));
  }
  impl_->record(key, s->get());
  return s->get();
}

std::string ParamReader::choice(std::string_view key,
                                std::initializer_list<std::string_view> allowed) {
  return choice_among(key, std::vector<std::string_view>(allowed));
}

void ParamReader::reject(std::string_view key, const std::string& expected, const std::string& got) const {
  impl_->fail(key, expected, got);
}

void ParamReader::refuse(std::string_view key, const std::string& why) const {
  const auto where = impl_->origin(key);
  throw ParamError(where.file.string() + ": key '" + where.key + "': " + why);
}

void ParamReader::finish() {
  std::vector<std::string> problems;
  for (const auto& [key, where] : impl_->set.origins) {
    if (!impl_->in_scope(key) || impl_->read_keys.contains(key)) continue;
    std::string problem = where.file.string() + ": unknown key '" + where.key + "'";
    if (const std::string near = impl_->suggestion(key); !near.empty()) {
      problem += " (did you mean '" + impl_->origin(near).key + "'?)";
    } else {
      problem += " (not a parameter of this stage)";
    }
    problems.push_back(problem);
  }
  if (!problems.empty()) {
    std::string message;
    for (const auto& p : problems) message += (message.empty() ? "" : "\n") + p;
    throw ParamError(message);
  }
  impl_->finished = true;
}

std::string ParamReader::canonical_text() const {
  if (!impl_->finished) throw std::logic_error("ParamReader::canonical_text before finish()");
  return canonical_text_of(impl_->resolved);
}

std::string ParamReader::hash() const { return sha256_hex(canonical_text()); }

template double ParamReader::require<double>(std::string_view, Range);
template std::int64_t ParamReader::require<std::int64_t>(std::string_view, Range);
template bool ParamReader::require<bool>(std::string_view, Range);
template std::string ParamReader::require<std::string>(std::string_view, Range);
template std::vector<double> ParamReader::require<std::vector<double>>(std::string_view, Range);
template std::vector<std::int64_t> ParamReader::require<std::vector<std::int64_t>>(std::string_view,
                                                                                   Range);
template double ParamReader::optional<double>(std::string_view, double, Range);
template std::int64_t ParamReader::optional<std::int64_t>(std::string_view, std::int64_t, Range);
template bool ParamReader::optional<bool>(std::string_view, bool, Range);
template std::string ParamReader::optional<std::string>(std::string_view, std::string, Range);
template std::vector<double> ParamReader::optional<std::vector<double>>(std::string_view,
                                                                        std::vector<double>, Range);
template std::vector<std::int64_t> ParamReader::optional<std::vector<std::int64_t>>(
    std::string_view, std::vector<std::int64_t>, Range);

}  // namespace fragsim::io
