// The one escaper behind the canonical parameter text (TOML), the schema JSON and the XDMF XML.
#include <gtest/gtest.h>

#include "fragsim/io/text_escape.hpp"

namespace fragsim::io {
namespace {

TEST(TextEscape, QuotedUsesTheShortEscapesTomlAndJsonShare) {
  EXPECT_EQ(double_quoted("plain"), "\"plain\"");
  EXPECT_EQ(double_quoted("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(double_quoted("\b\t\n\f\r"), "\"\\b\\t\\n\\f\\r\"");
}

TEST(TextEscape, QuotedWritesOtherControlCharactersAsUnicodeEscapes) {
  EXPECT_EQ(double_quoted(std::string_view("\x01\x1f\x7f", 3)), "\"\\u0001\\u001F\\u007F\"");
  EXPECT_EQ(double_quoted("µ ×"), "\"µ ×\"") << "text above ASCII passes through as UTF-8";
}

TEST(TextEscape, XmlEscapesMarkupAndLeavesControlsAlone) {
  EXPECT_EQ(xml_escaped("a<b>&\"c\""), "a&lt;b&gt;&amp;&quot;c&quot;");
  EXPECT_EQ(xml_escaped("tab\there"), "tab\there");
}

}  // namespace
}  // namespace fragsim::io
