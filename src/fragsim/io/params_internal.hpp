// Private to fragsim_io: what the parameter files (params_*.cpp) share, the key and TOML text
// helpers of the canonical text and the parameter set's tables. Not installed, not included by any
// public header.
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "fragsim/io/params.hpp"

namespace fragsim::io {

namespace detail {

namespace fs = std::filesystem;
using KeyPath = std::vector<std::string>;

// ---- keys and canonical text (params_canonical.cpp) ------------------------------------------

/// The segments of `path` from `first` on, joined by '.'.
std::string join(const KeyPath& path, std::size_t first = 0);
/// "a.b.c" -> {"a", "b", "c"}.
KeyPath split_key(std::string_view key);
/// Letters, digits, '_' and '-' only (a TOML bare key).
bool is_bare_key(std::string_view key);
/// A value in TOML syntax, on one line (floats in their shortest exact form).
std::string format_node(const toml::node& node);
/// Calls fn(path, node) for every value that is not a non-empty table, in key order.
void for_each_leaf(const toml::table& table, KeyPath& path,
                   const std::function<void(const KeyPath&, const toml::node&)>& fn);
/// Whether dotted `key` is one of the prefixes in `scope` or below one (all keys when empty).
bool key_in_scope(std::string_view key, const std::vector<std::string>& scope);
/// One "key = value" line per leaf of `root` within `scope` (all when empty), sorted by key.
std::string canonical_text_of(const toml::table& root, const std::vector<std::string>& scope = {});
/// Inserts a copy of `node` (any concrete TOML type) into `table` under `key`.
void insert_copy(toml::table& table, const std::string& key, const toml::node& node);

/// Where a key comes from.
struct Origin {
  fs::path file;
  std::string key;  ///< the key as written in that file
};

}  // namespace detail

struct ParamSet::Impl {
  toml::table root;                                            ///< section -> its table
  std::map<std::string, std::filesystem::path, std::less<>> section_files;  ///< section -> base file
  std::map<std::string, detail::Origin, std::less<>> origins;  ///< full leaf key -> origin

  std::string loaded_sections() const {
    std::string out;
    for (const auto& [section, file] : section_files) out += (out.empty() ? "" : ", ") + section;
    return out.empty() ? "none" : out;
  }

  /// Replaces the values of `base` (the section path.front()) with those of `over`, read from
  /// `file`; every key must exist in the base file.
  void merge(toml::table& base, const toml::table& over, detail::KeyPath& path,
             const std::filesystem::path& file);
};

}  // namespace fragsim::io
