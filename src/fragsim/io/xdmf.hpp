// XDMF 3 sidecars (.xmf) so that ParaView opens an artifact's particles (or any point set, such as
// broken-beam midpoints) as points carrying their fields, and animates time series of them
// (temporal collections). A point set may take its positions and some fields from another HDF5
// file (the fragments' sidecar animates the impact's snapshots coloured by fragment id), named by
// its path relative to the sidecar's folder: keep the two files where they are, relative to each
// other.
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

/// A temporal collection (XDMF CollectionType="Temporal"): one point set per time, each with
/// its time_s set, in ascending time. Its datasets may lie in another HDF5 file (`steps_file`),
/// and fields of the artifact itself may be added to every step (`artifact_fields`, after the
/// step's own): the fragments' sidecar shows the impact's snapshots with each sphere's fragment.
struct XdmfTimeSeries {
  std::string name;
  std::vector<XdmfPointSet> steps;
  std::filesystem::path steps_file;          ///< holds the steps' datasets; empty: the artifact
  std::vector<std::string> artifact_fields;  ///< (N) datasets of the artifact, shown at every step
};

/// Writes "<artifact stem>.xmf" next to the committed artifact and returns its path. Types and
/// shapes come from the HDF5 file itself, so the sidecar cannot disagree with it; a field whose
/// row count differs from its point set's is an error. Empty point sets are left out (ParaView
/// rejects zero-sized arrays). The sidecar is written atomically, like artifacts.
std::filesystem::path write_xdmf_sidecar(const std::filesystem::path& artifact,
                                         const std::vector<XdmfPointSet>& point_sets);
/// The same with static point sets (no time_s) beside time series: a collection per series with
/// steps (a series without any, or with only empty point sets, is left out).
std::filesystem::path write_xdmf_sidecar(const std::filesystem::path& artifact,
                                         const std::vector<XdmfPointSet>& static_sets,
                                         const std::vector<XdmfTimeSeries>& series);

}  // namespace fragsim::io
