// Escaping text for the formats the artifacts' side files are written in: one loop, a table per
// format.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace fragsim::io {

/// One character and what stands for it.
struct Escape {
  char c;
  std::string_view replacement;
};

/// `text` with each character of `table` replaced; with `unicode_controls`, other control
/// characters (below 0x20, and DEL) as \uXXXX.
std::string escaped(std::string_view text, std::span<const Escape> table, bool unicode_controls);

/// A double-quoted string, escaped as TOML basic strings and JSON strings both read it.
std::string double_quoted(std::string_view text);

/// Text for XML character data and attribute values.
std::string xml_escaped(std::string_view text);

}  // namespace fragsim::io
