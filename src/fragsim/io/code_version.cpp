#include "fragsim/io/code_version.hpp"

#include "fragsim_io_code_version_generated.hpp"

namespace fragsim::io {

std::string_view build_code_version() { return FRAGSIM_GIT_DESCRIBE; }

}  // namespace fragsim::io
