// Tables shipped in data/ (cooling functions, reference solutions), found by name.
//
// A parameter that takes a table accepts a path or a name: `Cooling:table: m-10` is
// data/sd93/m-10.cie. Names are looked up, in order, in $PROTOGAL_DATA_DIR, in the
// installed share folder beside the executable (PREFIX/bin/../share/protogal/data) and in
// the source tree's data/, so the tools work from a build tree and from an installation.
#pragma once
#include <string>
#include <vector>

namespace protogal {

/// One kind of table: its folder under data/ and the extension its files carry.
struct DataKind {
  std::string folder;     ///< e.g. "sd93"
  std::string extension;  ///< e.g. ".cie" (may be empty)
};

inline const DataKind kCoolingTables{"sd93", ".cie"};
inline const DataKind kEvrardReferences{"evrard", ""};

/// The data folders searched for names, in order (those that exist).
std::vector<std::string> data_directories();

/// The names of every table of `kind` found in the data folders, sorted.
std::vector<std::string> data_names(const DataKind& kind);

/// `value` of parameter `key` ("Cooling:table") as a readable path: an existing file as
/// given, otherwise a name looked up as FOLDER/NAME+EXTENSION. Throws InputError naming the
/// key, the folders searched and the names available.
std::string resolve_data_file(const std::string& value, const DataKind& kind, const std::string& key);

}  // namespace protogal
