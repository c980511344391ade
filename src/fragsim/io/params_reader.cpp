// ParamReader: typed, range-checked reads of a parameter set within a scope, the record of what
// was read (defaults included) for the canonical text, and the refusal of keys nobody read.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>

#include "fragsim/io/hash.hpp"
#include "fragsim/io/params_internal.hpp"
#include "fragsim/io/text_escape.hpp"

namespace fragsim::io {

using namespace detail;

namespace {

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
    expected += (k == 0 ? " " : ", ") + double_quoted(allowed[k]);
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
