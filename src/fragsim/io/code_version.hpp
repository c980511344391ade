// The code version this library was built from, for the provenance of every artifact.
#pragma once

#include <string_view>

namespace fragsim::io {

/// The compiled code's version, taken at build time: the newest commit touching src/, stages/ or
/// CMakeLists.txt, "-dirty" with uncommitted changes there (code_version.cmake; the generated
/// header changes only when the answer does). "unknown" outside a git checkout.
[[nodiscard]] std::string_view build_code_version();

}  // namespace fragsim::io
