// Reads legacy GADGET binary snapshots: SnapFormat 1 and 2, either byte order, single or
// multi-file (NAME.0, NAME.1, ...).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>

#include "error.hpp"
#include "log.hpp"
#include "snapshot_detail.hpp"

namespace protogal::snapshot_detail {

namespace {

namespace fs = std::filesystem;

/// Fortran-record reader for legacy GADGET binary snapshots, either byte order.
class BinaryFile {
 public:
  explicit BinaryFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError("'" + path + "': cannot open");
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) throw InputError("'" + path + "': cannot tell its size: " + ec.message());
    const uint32_t first = raw32();
    const uint32_t swapped = bswap(first);
    if (first == 256 || first == 8) swap_ = false;
    else if (swapped == 256 || swapped == 8) swap_ = true;
    else throw InputError("'" + path + "': not an HDF5 file, nor a GADGET binary snapshot (first record length " +
                          std::to_string(first) + ", expected 256 or 8)");
    format2_ = (swap_ ? swapped : first) == 8;
    in_.seekg(0);
  }
  bool format2() const { return format2_; }
  bool swapped() const { return swap_; }
  /// The next block: its format-2 label (empty in format 1) and its bytes; false at the end.
  bool next(std::string& label, std::vector<char>& bytes) {
    label.clear();
    if (in_.peek() == EOF) return false;
    if (format2_) {
      std::vector<char> tag;
      record(tag);
      if (tag.size() != 8) throw InputError("'" + path_ + "': a format-2 block label record is not 8 bytes");
      label.assign(tag.data(), 4);
      while (!label.empty() && label.back() == ' ') label.pop_back();
      if (in_.peek() == EOF) throw InputError("'" + path_ + "': truncated after block label " + label);
    }
    record(bytes);
    return true;
  }
  uint32_t u32(const char* p) const { return fix(*reinterpret_cast<const uint32_t*>(p)); }
  double f64(const char* p) const {
    uint64_t v;
    std::memcpy(&v, p, 8);
    if (swap_) v = __builtin_bswap64(v);
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }
  float f32(const char* p) const {
    uint32_t v = u32(p);
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  uint64_t u64(const char* p) const {
    uint64_t v;
    std::memcpy(&v, p, 8);
    return swap_ ? __builtin_bswap64(v) : v;
  }
  const std::string& path() const { return path_; }

 private:
  static uint32_t bswap(uint32_t v) { return __builtin_bswap32(v); }
  uint32_t fix(uint32_t v) const { return swap_ ? bswap(v) : v; }
  uint32_t raw32() {
    uint32_t v = 0;
    in_.read(reinterpret_cast<char*>(&v), 4);
    if (in_.gcount() != 4) throw InputError("'" + path_ + "': truncated (a record marker is cut off)");
    return v;
  }
  void record(std::vector<char>& bytes) {
    const uint32_t len = fix(raw32());
    // The length comes from the file: checked against what is left of it before anything
    // is allocated.
    const auto at = static_cast<uint64_t>(in_.tellg());
    if (uint64_t(len) + 4 > size_ - std::min<uint64_t>(at, size_))
      throw InputError("'" + path_ + "': a record claims " + std::to_string(len) + " bytes, more than the " +
                       std::to_string(size_ - std::min<uint64_t>(at, size_)) + " left in the file (truncated or damaged)");
    bytes.resize(len);
    in_.read(bytes.data(), len);
    if (uint32_t(in_.gcount()) != len) throw InputError("'" + path_ + "': truncated inside a record of " + std::to_string(len) + " bytes");
    if (fix(raw32()) != len) throw InputError("'" + path_ + "': record markers disagree (damaged file)");
  }
  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  bool swap_ = false, format2_ = false;
};

/// Values of a block as doubles, float32 or float64 by its length.
std::vector<double> block_reals(const BinaryFile& f, const std::vector<char>& b, size_t count, const std::string& what) {
  // `count` comes from the header: the block's real length is checked before allocating.
  if (count > 0 && b.size() != 4 * count && b.size() != 8 * count)
    throw InputError("'" + f.path() + "': block " + what + " holds " + std::to_string(b.size()) + " bytes, expected " +
                     std::to_string(count) + " float32 or float64 values");
  std::vector<double> out(count);
  if (b.size() == 4 * count) {
    for (size_t i = 0; i < count; ++i) out[i] = f.f32(b.data() + 4 * i);
  } else {
    for (size_t i = 0; i < count; ++i) out[i] = f.f64(b.data() + 8 * i);
  }
  return out;
}

void read_binary_piece(const std::string& path, std::array<TypeData, num_types>& data,
                       std::array<uint64_t, num_types>& total, SnapshotHeader& hd, int& num_files, bool first) {
  BinaryFile f(path);
  std::string label;
  std::vector<char> b;
  if (!f.next(label, b) || b.size() != 256)
    throw InputError("'" + path + "': the header record must be 256 bytes");
  std::array<uint64_t, num_types> n{};
  double masstable[num_types];
  for (int t = 0; t < num_types; ++t) {
    n[t] = f.u32(b.data() + 4 * t);
    masstable[t] = f.f64(b.data() + 24 + 8 * t);
  }
  if (first) {
    hd.time = f.f64(b.data() + 72);
    hd.redshift = f.f64(b.data() + 80);
    num_files = int(f.u32(b.data() + 124));
    hd.box_size = f.f64(b.data() + 128);
    hd.cosmology.omega0 = f.f64(b.data() + 136);
    hd.cosmology.omega_lambda = f.f64(b.data() + 144);
    hd.cosmology.hubble_param = f.f64(b.data() + 152);
    hd.has_cosmology = hd.cosmology.omega0 > 0 && hd.cosmology.hubble_param > 0;
    hd.comoving = hd.has_cosmology && hd.redshift > 0;
    hd.format = std::string("GADGET binary, SnapFormat ") + (f.format2() ? "2" : "1") +
                (f.swapped() ? ", byte-swapped" : ", native byte order");
    hd.units_source = "GADGET defaults (kpc/h, 1e10 Msun/h, km/s): binary snapshots carry no units";
    hd.units.G = hd.units.G_from_units();
  }
  const uint64_t nall = std::accumulate(n.begin(), n.end(), uint64_t(0));
  uint64_t nmass = 0;
  for (int t = 0; t < num_types; ++t)
    if (masstable[t] == 0) nmass += n[t];
  // Format 1 has a fixed order; format 2 names its blocks.
  static const char* order[] = {"POS", "VEL", "ID", "MASS", "U", "RHO", "HSML"};
  std::map<std::string, std::vector<char>> blocks;
  for (int k = 0; f.next(label, b); ++k) {
    if (!f.format2()) {
      if (k == 3 && nmass == 0) ++k;  // no MASS block when every type has a MassTable entry
      if (k >= 7) break;
      label = order[k];
    }
    blocks[label] = b;
  }
  for (const char* need : {"POS", "VEL", "ID"})
    if (!blocks.count(need)) throw InputError("'" + path + "': missing block " + std::string(need));
  const auto pos = block_reals(f, blocks["POS"], 3 * nall, "POS");
  const auto vel = block_reals(f, blocks["VEL"], 3 * nall, "VEL");
  const auto& idb = blocks["ID"];
  const bool long_ids = idb.size() == 8 * nall;
  if (!long_ids && idb.size() != 4 * nall)
    throw InputError("'" + path + "': block ID holds " + std::to_string(idb.size()) + " bytes for " +
                     std::to_string(nall) + " particles");
  std::vector<double> mass;
  if (nmass > 0) {
    if (!blocks.count("MASS")) throw InputError("'" + path + "': missing block MASS (a MassTable entry is 0)");
    mass = block_reals(f, blocks["MASS"], nmass, "MASS");
  }
  const uint64_t ng = n[type_gas];
  std::vector<double> u, rho, hsml;
  if (ng > 0) {
    if (!blocks.count("U")) throw InputError("'" + path + "': missing block U (required for gas particles)");
    u = block_reals(f, blocks["U"], ng, "U");
    if (blocks.count("RHO")) rho = block_reals(f, blocks["RHO"], ng, "RHO");
    if (blocks.count("HSML")) hsml = block_reals(f, blocks["HSML"], ng, "HSML");
  }
  size_t off = 0, moff = 0;
  for (int t = 0; t < num_types; ++t) {
    TypeData& d = data[t];
    for (uint64_t k = 0; k < n[t]; ++k, ++off) {
      for (int c = 0; c < 3; ++c) {
        d.pos.push_back(pos[3 * off + c]);
        d.vel.push_back(vel[3 * off + c]);
      }
      d.id.push_back(long_ids ? f.u64(idb.data() + 8 * off) : f.u32(idb.data() + 4 * off));
      d.mass.push_back(masstable[t] == 0 ? mass[moff++] : masstable[t]);
      if (t == type_gas) {
        d.u.push_back(u[k]);
        d.rho.push_back(rho.empty() ? 0.0 : rho[k]);
        d.hsml.push_back(hsml.empty() ? 0.0 : hsml[k]);
      }
    }
    total[t] += n[t];
  }
}

}  // namespace

Snapshot read_gadget_binary(const std::string& path) {
  // Single file, or pieces NAME.0, NAME.1, ... (pass NAME.0 or NAME).
  std::string first = path;
  if (!fs::exists(first) && fs::exists(path + ".0")) first = path + ".0";
  Snapshot snap;
  std::array<TypeData, num_types> data;
  std::array<uint64_t, num_types> total{};
  int num_files = 1;
  read_binary_piece(first, data, total, snap.header, num_files, true);
  if (num_files > 1) {
    static const std::regex piece(R"((.*)\.0$)");
    std::smatch m;
    if (!std::regex_match(first, m, piece))
      throw InputError("'" + first + "': the header says " + std::to_string(num_files) +
                       " files but the name does not end in .0, so the other pieces cannot be found");
    for (int k = 1; k < num_files; ++k) {
      const std::string name = m[1].str() + "." + std::to_string(k);
      if (!fs::exists(name)) throw InputError("'" + name + "': missing piece " + std::to_string(k) + " of a multi-file snapshot");
      read_binary_piece(name, data, total, snap.header, num_files, false);
    }
  }
  if (std::accumulate(total.begin(), total.end(), uint64_t(0)) == 0)
    throw InputError("'" + path + "': the snapshot holds no particles");
  assemble(std::move(data), total, snap);
  check_particles(path, snap.particles);
  return snap;
}

}  // namespace protogal::snapshot_detail
