#include "fof_catalogue.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>

#include "atomic_file.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"

namespace protogal {

namespace {

std::string units_note(const Snapshot& s) {
  return log::format("masses in internal units (%.6g g%s) and in Msun; positions (centre of mass) in internal "
                     "length units (%.6g cm%s)", s.header.units.mass_g, s.header.has_cosmology ? "/h" : "",
                     s.header.units.length_cm, s.header.has_cosmology ? "/h, comoving" : "");
}

void write_fof_catalogue_file(const std::string& path, const Snapshot& snap, const FofCatalogue& cat) {
  const SnapshotHeader& h = snap.header;
  const size_t n = cat.groups.size();
  uint64_t nids = 0;
  for (const auto& g : cat.groups) nids += g.len;
  ensure_parent_directory(path);
  AtomicPath out(path);
  {
    h5::Handle f = h5::create_file(out.temp());
    {
      h5::Handle hd = h5::create_group(f.get(), "Header");
      // GADGET-4's names, and the GADGET-3/AREPO spelling Nsubgroups_* that yt reads.
      h5::write_attr(hd.get(), "Ngroups_ThisFile", int64_t(n));
      h5::write_attr(hd.get(), "Ngroups_Total", int64_t(n));
      h5::write_attr(hd.get(), "Nids_ThisFile", int64_t(nids));
      h5::write_attr(hd.get(), "Nids_Total", int64_t(nids));
      for (const char* k : {"Nsubhalos_ThisFile", "Nsubhalos_Total", "Nsubgroups_ThisFile", "Nsubgroups_Total"})
        h5::write_attr(hd.get(), k, int64_t(0));
      h5::write_attr(hd.get(), "NumFiles", int32_t(1));
      h5::write_attr(hd.get(), "Time", h.time);
      h5::write_attr(hd.get(), "Redshift", h.redshift);
      h5::write_attr(hd.get(), "BoxSize", h.box_size);
      h5::write_attr(hd.get(), "Omega0", h.cosmology.omega0);
      h5::write_attr(hd.get(), "OmegaLambda", h.cosmology.omega_lambda);
      h5::write_attr(hd.get(), "HubbleParam", h.cosmology.hubble_param);
      h5::write_attr(hd.get(), "LinkingLength", cat.linking_length);
      h5::write_attr(hd.get(), "Selection", cat.selection);
      // No Header "Code" attribute: yt 4.1.4's snapshot frontend accepts any file whose Code
      // is not "SWIFT", overriding its own veto on /Group, and the catalogue turns ambiguous.
      h5::write_attr(hd.get(), "Producer", std::string("protogal-fof"));
    }
    write_parameters_group(f.get(), snap, nullptr);
    h5::Handle g = h5::create_group(f.get(), "Group");
    std::vector<double> mass(n), pos(3 * n), vel(3 * n), mass_type(6 * n), ascale(n, h.time);
    std::vector<uint64_t> len(n), len_type(6 * n), offset_type(6 * n);
    std::vector<uint64_t> ids, group_nr;
    ids.reserve(nids);
    group_nr.reserve(nids);
    for (size_t k = 0; k < n; ++k) {
      const FofGroup& gr = cat.groups[k];
      len[k] = gr.len;
      mass[k] = gr.mass;
      for (int d = 0; d < 3; ++d) {
        pos[3 * k + d] = gr.pos[d];
        vel[3 * k + d] = gr.vel[d];
      }
      // Members are listed by type within the group: offsets index /IDs/ID.
      std::array<uint64_t, num_types> first{};
      uint64_t at = ids.size();
      for (int t = 0; t < num_types; ++t) {
        first[t] = at;
        at += gr.len_type[t];
      }
      for (uint64_t id : gr.ids) {
        ids.push_back(id);
        group_nr.push_back(k);
      }
      for (int t = 0; t < num_types; ++t) {
        len_type[6 * k + t] = gr.len_type[t];
        mass_type[6 * k + t] = gr.mass_type[t];
        offset_type[6 * k + t] = first[t];
      }
    }
    h5::write_dataset(g.get(), "GroupLen", len.data(), n);
    h5::write_dataset(g.get(), "GroupMass", mass.data(), n, 1);
    h5::write_dataset(g.get(), "GroupPos", pos.data(), n, 3);
    h5::write_dataset(g.get(), "GroupVel", vel.data(), n, 3);
    h5::write_dataset(g.get(), "GroupLenType", len_type.data(), n, 6);
    h5::write_dataset(g.get(), "GroupMassType", mass_type.data(), n, 6);
    h5::write_dataset(g.get(), "GroupOffsetType", offset_type.data(), n, 6);
    h5::write_dataset(g.get(), "GroupAscale", ascale.data(), n, 1);
    h5::create_group(f.get(), "Subhalo");
    h5::Handle idg = h5::create_group(f.get(), "IDs");
    h5::write_dataset(idg.get(), "ID", ids.data(), ids.size());
    h5::write_dataset(idg.get(), "GroupNr", group_nr.data(), group_nr.size());  // each listed particle's group
    h5::finish_file(f);
  }
  out.commit();
}

}  // namespace

void write_fof_catalogue(const std::string& path, const Snapshot& snap, const FofCatalogue& cat) {
  write_named(path, [&] { write_fof_catalogue_file(path, snap, cat); });
}

std::string snapshot_number(const std::string& path, size_t index) {
  std::smatch m;
  std::string stem = std::filesystem::path(path).stem().string();
  // A piece of a multi-file set, snap_005.2.hdf5, is numbered by its set.
  if (std::regex_match(stem, m, std::regex("(.*[0-9])\\.[0-9]+$"))) stem = m[1];
  if (std::regex_search(stem, m, std::regex("([0-9]+)$"))) return m[1];
  return log::format("%04zu", index);
}

std::vector<double> write_fof_outputs(const std::string& dir, const std::string& snap_path, const std::string& num,
                                      const Snapshot& s, const FofCatalogue& cat) {
  const std::string tab = "fof_tab_" + num + ".hdf5";
  write_fof_catalogue(dir + "/" + tab, s, cat);
  // yt 4.1's FoF reader opens NAME.0.hdf5 even for a single file (GADGET-3's naming):
  // a link under that name lets yt.load("fof_tab_NNNN.hdf5") work as is.
  const std::filesystem::path link = dir + "/fof_tab_" + num + ".0.hdf5";
  std::error_code ec;
  std::filesystem::remove(link, ec);
  std::filesystem::create_symlink(tab, link, ec);
  const double msun = physical_scale(s.header).msun;
  CsvTable t;
  t.comments = {"friends-of-friends groups of " + snap_path + ": " + cat.selection, units_note(s),
                "dm_mass: every non-gas type"};
  t.columns = {"rank", "len", "len_gas", "mass", "gas_mass", "dm_mass", "mass_Msun", "x", "y", "z"};
  for (size_t g = 0; g < cat.groups.size(); ++g) {
    const FofGroup& gr = cat.groups[g];
    t.rows.push_back({double(g), double(gr.len), double(gr.len_type[type_gas]), gr.mass, gr.mass_type[type_gas],
                      gr.mass - gr.mass_type[type_gas], gr.mass * msun, gr.pos[0], gr.pos[1], gr.pos[2]});
  }
  write_csv(dir + "/groups_" + num + ".csv", t);
  if (cat.groups.empty()) return {s.header.time, s.header.redshift, 0, 0, 0, 0, 0, 0, 0, NAN, NAN, NAN};
  const FofGroup& gr = cat.groups.front();
  const double gas = gr.mass_type[type_gas];
  return {s.header.time, s.header.redshift, double(cat.groups.size()), double(gr.len), gr.mass,
          gas, gr.mass - gas, gr.mass * msun, gas * msun, gr.pos[0], gr.pos[1], gr.pos[2]};
}

CsvTable largest_group_table(std::vector<std::vector<double>> rows, const Snapshot& units_of) {
  CsvTable largest;
  largest.columns = {"time", "redshift", "groups", "len", "mass", "gas_mass", "dm_mass", "mass_Msun",
                     "gas_mass_Msun", "x", "y", "z"};
  std::sort(rows.begin(), rows.end());
  largest.rows = std::move(rows);
  largest.comments = {"the largest friends-of-friends group (by particle number) of each snapshot", units_note(units_of)};
  return largest;
}

}  // namespace protogal
