// Numbers in messages and tables: printf's %g with a chosen number of significant digits, the
// one formatter of the stages' error messages.
#pragma once

#include <cstdio>
#include <string>

namespace fragsim {

/// Digits that reproduce a double exactly: for values quoted from an artifact.
inline constexpr int kRoundTripDigits = 17;

inline std::string number_text(double x, int significant_digits = 6) {
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", significant_digits, x);
  return text;
}

}  // namespace fragsim
