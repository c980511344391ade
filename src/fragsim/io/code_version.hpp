// The code version this library was built from, for the provenance of every artifact.
#pragma once

#include <string_view>

namespace fragsim::io {

/// `git describe --always --dirty` of the source tree, taken at build time (every build re-runs
/// it; the generated header changes only when the answer does). "unknown" outside a git checkout.
[[nodiscard]] std::string_view build_code_version();

}  // namespace fragsim::io
