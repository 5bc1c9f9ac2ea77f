// protogal-map's FITS file (docs/file-formats.md): an empty primary HDU with the
// snapshot's metadata, then one image HDU per species and view, surface density in
// M_sun/kpc^2 (physical) with a linear WCS in physical kpc, checksums on every HDU.
#pragma once
#include <string>
#include <vector>

#include "map.hpp"

namespace protogal {

/// Projects every layer in the three views of `fr` and writes the FITS file `out`
/// (atomically: complete under its name, or absent).
void write_map_fits(const std::string& out, const std::string& snap_path, const Snapshot& s, const MapFrame& fr,
                    double frame_kpc, const std::vector<MapLayer>& layers);

}  // namespace protogal
