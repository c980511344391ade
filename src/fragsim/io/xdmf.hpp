// XDMF 3 sidecars (.xmf) so that ParaView opens an artifact's particles (or any point set, such as
// broken-beam midpoints) as points carrying their fields.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fragsim::io {

/// One point set of an artifact: positions (N, 3) and fields with N rows, all datasets in it.
struct XdmfPointSet {
  std::string name;                 ///< grid name shown in ParaView, e.g. "particles"
  std::string positions;            ///< dataset (N, 3), e.g. "particles/position_m"
  std::vector<std::string> fields;  ///< (N) scalars, (N, 3) vectors, (N, c) others
  std::optional<double> time_s;     ///< set on all or none; all set: a time series (snapshots)
};

/// Writes "<artifact stem>.xmf" next to the committed artifact and returns its path. Types and
/// shapes come from the HDF5 file itself, so the sidecar cannot disagree with it; a field whose
/// row count differs from its point set's is an error. Empty point sets are left out (ParaView
/// rejects zero-sized arrays). The sidecar is written atomically, like artifacts.
std::filesystem::path write_xdmf_sidecar(const std::filesystem::path& artifact,
                                         const std::vector<XdmfPointSet>& point_sets);

}  // namespace fragsim::io
