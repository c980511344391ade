// Canonical text of parameters: keys in TOML syntax, values in their shortest exact form, one
// sorted "key = value" line per leaf (what stages record in artifacts and hash).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "fragsim/io/params_internal.hpp"
#include "fragsim/io/text_escape.hpp"

namespace fragsim::io::detail {

std::string join(const KeyPath& path, std::size_t first) {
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


namespace {

std::string toml_key(std::string_view segment) {
  return is_bare_key(segment) ? std::string(segment) : double_quoted(segment);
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

}  // namespace

std::string format_node(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return double_quoted(node.as_string()->get());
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

std::string canonical_text_of(const toml::table& root, const std::vector<std::string>& scope) {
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

}  // namespace fragsim::io::detail
