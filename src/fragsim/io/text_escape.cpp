#include "fragsim/io/text_escape.hpp"

#include <cstdio>

namespace fragsim::io {

std::string escaped(std::string_view text, std::span<const Escape> table, bool unicode_controls) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const Escape* e = table.data();
    while (e != table.data() + table.size() && e->c != c) ++e;
    if (e != table.data() + table.size()) {
      out += e->replacement;
    } else if (unicode_controls && (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

std::string double_quoted(std::string_view text) {
  // The short escapes TOML (1.0, "Basic strings") and JSON (RFC 8259 §7) share.
  static constexpr Escape kShort[] = {{'"', "\\\""}, {'\\', "\\\\"}, {'\b', "\\b"}, {'\t', "\\t"},
                                      {'\n', "\\n"}, {'\f', "\\f"},  {'\r', "\\r"}};
  std::string out(1, '"');
  out += escaped(text, kShort, true);
  out += '"';
  return out;
}

std::string xml_escaped(std::string_view text) {
  static constexpr Escape kXml[] = {{'&', "&amp;"}, {'<', "&lt;"}, {'>', "&gt;"}, {'"', "&quot;"}};
  return escaped(text, kXml, false);
}

}  // namespace fragsim::io
