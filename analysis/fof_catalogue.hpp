// What protogal-fof writes for each snapshot: the GADGET-4-style catalogue fof_tab_NNNN.hdf5
// (with the NAME.0.hdf5 link yt looks for), groups_NNNN.csv, and the row of the largest
// group for largest.csv (docs/file-formats.md).
#pragma once
#include <string>
#include <vector>

#include "csv.hpp"
#include "fof.hpp"

namespace protogal {

/// Writes the catalogue as GADGET-4's fof_tab_NNN.hdf5 (atomically).
void write_fof_catalogue(const std::string& path, const Snapshot& snap, const FofCatalogue& cat);

/// The snapshot number of a name like snap_0012.hdf5 or a piece snap_0012.3.hdf5 ("0012"),
/// else `index` as four digits.
std::string snapshot_number(const std::string& path, size_t index);

/// Writes fof_tab_NUM.hdf5, its fof_tab_NUM.0.hdf5 link and groups_NUM.csv into `dir` for
/// the snapshot `snap_path`; returns the largest group's row of largest.csv.
std::vector<double> write_fof_outputs(const std::string& dir, const std::string& snap_path, const std::string& num,
                                      const Snapshot& snap, const FofCatalogue& cat);

/// largest.csv from the rows of write_fof_outputs (sorted by time), with `units_of` for the notes.
CsvTable largest_group_table(std::vector<std::vector<double>> rows, const Snapshot& units_of);

}  // namespace protogal
