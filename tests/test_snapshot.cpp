// GADGET-style HDF5 snapshots: exact round trip, multi-file reading, and refusal of bad files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "error.hpp"
#include "hdf5_util.hpp"
#include "snapshot.hpp"

using namespace protogal;
namespace fs = std::filesystem;

namespace {

std::string temp_path(const std::string& name) {
  const auto dir = fs::temp_directory_path() / "protogal_test_snapshot";
  fs::create_directories(dir);
  return (dir / name).string();
}

Snapshot make_snapshot(size_t n_gas, size_t n_dm, uint64_t first_id = 1) {
  Snapshot s;
  s.particles.resize(n_gas + n_dm, n_gas);
  for (size_t i = 0; i < n_gas + n_dm; ++i) {
    auto& p = s.particles;
    p.type[i] = i < n_gas ? type_gas : type_dm;
    p.id[i] = first_id + i;
    p.mass[i] = 0.5 + 0.001 * double(i);
    p.pos[i] = Vec3(std::sin(1.0 * i), std::cos(2.0 * i), 1e-3 * double(i));
    p.vel[i] = Vec3(1.0 / (i + 1), -2.0, 3.0 * i);
    p.pot[i] = -1.0 - double(i);
    if (i < n_gas) p.internal_energy[i] = 10.0 + i;
  }
  s.header.time = 0.25;
  s.header.units.G = 1;
  return s;
}

std::string read_error(const std::string& path) {
  try {
    read_snapshot(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// A raw file with a Header claiming `claimed` type-1 particles and `actual` rows of data.
void write_raw(const std::string& path, uint64_t claimed, uint64_t actual, bool float_ids, bool header = true) {
  h5::Handle f = h5::create_file(path);
  if (header) {
    h5::Handle h = h5::create_group(f.get(), "Header");
    h5::write_attr(h.get(), "NumPart_ThisFile", std::vector<uint64_t>{0, claimed, 0, 0, 0, 0});
    h5::write_attr(h.get(), "MassTable", std::vector<double>{0, 1.0, 0, 0, 0, 0});
    h5::write_attr(h.get(), "Time", 0.0);
    h5::write_attr(h.get(), "BoxSize", 10.0);
  }
  h5::Handle g = h5::create_group(f.get(), "PartType1");
  std::vector<double> xyz(3 * actual, 1.0);
  for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = double(i);
  h5::write_dataset(g.get(), "Coordinates", xyz.data(), actual, 3);
  h5::write_dataset(g.get(), "Velocities", xyz.data(), actual, 3);
  std::vector<double> fid(actual);
  std::vector<uint64_t> uid(actual);
  for (size_t i = 0; i < actual; ++i) fid[i] = uid[i] = i + 1;
  if (float_ids) h5::write_dataset(g.get(), "ParticleIDs", fid.data(), actual, 1);
  else h5::write_dataset(g.get(), "ParticleIDs", uid.data(), actual);
}

}  // namespace

TEST(Snapshot, RoundTripIsExact) {
  const Snapshot a = make_snapshot(5, 7);
  const std::string path = temp_path("roundtrip.hdf5");
  write_snapshot(path, a, nullptr);
  const Snapshot b = read_snapshot(path);
  ASSERT_EQ(b.particles.size(), 12u);
  EXPECT_EQ(b.particles.count(type_gas), 5u);
  EXPECT_EQ(b.header.time, 0.25);
  EXPECT_EQ(b.header.units.G, 1.0);
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(b.particles.id[i], a.particles.id[i]);
    EXPECT_EQ(b.particles.type[i], a.particles.type[i]);
    EXPECT_EQ(b.particles.mass[i], a.particles.mass[i]);
    EXPECT_EQ(b.particles.pos[i], a.particles.pos[i]);
    EXPECT_EQ(b.particles.vel[i], a.particles.vel[i]);
    EXPECT_EQ(b.particles.pot[i], a.particles.pot[i]);
  }
  EXPECT_EQ(b.particles.internal_energy, a.particles.internal_energy);
  EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));
}

TEST(Snapshot, ReadsMultiFileSnapshots) {
  const std::string base = temp_path("multi");
  write_snapshot(base + ".0.hdf5", make_snapshot(2, 3, 1), nullptr);
  write_snapshot(base + ".1.hdf5", make_snapshot(1, 4, 100), nullptr);
  for (int k = 0; k < 2; ++k) {
    h5::Handle f(H5Fopen((base + "." + std::to_string(k) + ".hdf5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::Handle h(H5Gopen2(f.get(), "Header", H5P_DEFAULT));
    h5::write_attr(h.get(), "NumFilesPerSnapshot", int32_t(2));
  }
  for (const std::string& name : {base + ".0.hdf5", base + ".1.hdf5", base}) {
    const Snapshot s = read_snapshot(name);
    ASSERT_EQ(s.particles.size(), 10u) << name;
    EXPECT_EQ(s.particles.count(type_gas), 3u);
    // Types stay grouped: gas of both pieces first, then DM of both pieces.
    EXPECT_EQ(s.particles.id[0], 1u);
    EXPECT_EQ(s.particles.id[2], 100u);
    EXPECT_EQ(s.particles.id[3], 3u);
    EXPECT_EQ(s.particles.id[6], 101u);
  }
  fs::remove(base + ".1.hdf5");
  EXPECT_NE(read_error(base + ".0.hdf5").find("missing piece 1 of 2"), std::string::npos);
}

TEST(Snapshot, RefusesBadFiles) {
  const std::string nohdr = temp_path("noheader.hdf5");
  write_raw(nohdr, 4, 4, false, false);
  EXPECT_NE(read_error(nohdr).find("missing group /Header"), std::string::npos) << read_error(nohdr);

  const std::string mismatch = temp_path("mismatch.hdf5");
  write_raw(mismatch, 5, 4, false);
  const std::string e1 = read_error(mismatch);
  EXPECT_NE(e1.find("Coordinates has shape (4, 3), expected (5, 3)"), std::string::npos) << e1;

  const std::string fid = temp_path("floatids.hdf5");
  write_raw(fid, 4, 4, true);
  EXPECT_NE(read_error(fid).find("ParticleIDs should hold integers"), std::string::npos) << read_error(fid);

  Snapshot dup = make_snapshot(0, 4);
  dup.particles.id[3] = dup.particles.id[1];
  const std::string dpath = temp_path("dup.hdf5");
  write_snapshot(dpath, dup, nullptr);
  EXPECT_NE(read_error(dpath).find("duplicate particle ID 2"), std::string::npos) << read_error(dpath);

  const std::string good = temp_path("good.hdf5");
  write_snapshot(good, make_snapshot(0, 1000), nullptr);
  const std::string cut = temp_path("truncated.hdf5");
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_NE(read_error(cut).find(cut), std::string::npos) << read_error(cut);

  const std::string text = temp_path("text.hdf5");
  std::ofstream(text) << "not hdf5\n";
  EXPECT_NE(read_error(text).find("not an HDF5 file"), std::string::npos);
  EXPECT_NE(read_error(temp_path("absent.hdf5")).find("no such file"), std::string::npos);
}

namespace {

/// Files laid out as other codes write them (docs/file-formats.md): GADGET-4 (uint64 counts,
/// no HighWord, masses in MassTable, cosmology and units only in /Parameters, float32,
/// uint32 IDs) and SWIFT (BoxSize 3-vector, /Units with SWIFT's names, no
/// NumFilesPerSnapshot, a Masses dataset).
void write_foreign(const std::string& path, bool swift, size_t n) {
  h5::Handle f = h5::create_file(path);
  {
    h5::Handle h = h5::create_group(f.get(), "Header");
    h5::write_attr(h.get(), "NumPart_ThisFile", std::vector<uint64_t>{0, n, 0, 0, 0, 0});
    h5::write_attr(h.get(), "NumPart_Total", std::vector<uint64_t>{0, n, 0, 0, 0, 0});
    h5::write_attr(h.get(), "MassTable", std::vector<double>{0, swift ? 0.0 : 2.5, 0, 0, 0, 0});
    h5::write_attr(h.get(), "Time", 0.0);
    if (swift) h5::write_attr(h.get(), "BoxSize", std::vector<double>{100, 100, 100});
    else h5::write_attr(h.get(), "NumFilesPerSnapshot", int32_t(1));
  }
  if (swift) {
    h5::Handle u = h5::create_group(f.get(), "Units");
    h5::write_attr(u.get(), "Unit length in cgs (U_L)", std::vector<double>{3.085678e24});
    h5::write_attr(u.get(), "Unit mass in cgs (U_M)", std::vector<double>{1.98841e43});
    h5::write_attr(u.get(), "Unit time in cgs (U_t)", std::vector<double>{3.085678e19});
  } else {
    h5::Handle p = h5::create_group(f.get(), "Parameters");
    h5::write_attr(p.get(), "Omega0", 0.3);
    h5::write_attr(p.get(), "OmegaLambda", 0.7);
    h5::write_attr(p.get(), "HubbleParam", 0.7);
    h5::write_attr(p.get(), "UnitLength_in_cm", 3.085678e21);
    h5::write_attr(p.get(), "UnitMass_in_g", 1.989e43);
    h5::write_attr(p.get(), "UnitVelocity_in_cm_per_s", 1e5);
  }
  h5::Handle g = h5::create_group(f.get(), "PartType1");
  std::vector<float> xyz(3 * n);
  for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = float(0.5 + 0.25 * std::sin(double(i)));
  hsize_t dims[2] = {n, 3};
  h5::Handle space(H5Screate_simple(2, dims, nullptr));
  for (const char* name : {"Coordinates", "Velocities"}) {
    h5::Handle ds(H5Dcreate2(g.get(), name, H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(ds.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz.data());
  }
  std::vector<uint32_t> ids(n);
  for (size_t i = 0; i < n; ++i) ids[i] = uint32_t(1000 + i);
  hsize_t d1 = n;
  h5::Handle s1(H5Screate_simple(1, &d1, nullptr));
  h5::Handle ds(H5Dcreate2(g.get(), "ParticleIDs", H5T_STD_U32LE, s1.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Dwrite(ds.get(), H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data());
  if (swift) {
    std::vector<double> m(n, 1.0 / double(n));
    h5::write_dataset(g.get(), "Masses", m.data(), n, 1);
  }
}

}  // namespace

TEST(Snapshot, ReadsOtherCodesLayouts) {
  const std::string g4 = temp_path("gadget4.hdf5");
  write_foreign(g4, false, 50);
  const Snapshot a = read_snapshot(g4);
  ASSERT_EQ(a.particles.size(), 50u);
  EXPECT_EQ(a.particles.mass[7], 2.5);  // from MassTable
  EXPECT_EQ(a.particles.id[3], 1003u);
  EXPECT_EQ(a.particles.pos[2][1], double(float(0.5 + 0.25 * std::sin(7.0))));
  EXPECT_TRUE(a.header.has_cosmology);
  EXPECT_EQ(a.header.cosmology.omega_lambda, 0.7);
  EXPECT_TRUE(a.header.units_in_file);

  const std::string sw = temp_path("swift.hdf5");
  write_foreign(sw, true, 40);
  const Snapshot b = read_snapshot(sw);
  ASSERT_EQ(b.particles.size(), 40u);
  EXPECT_EQ(b.header.box_size, 100.0);
  EXPECT_TRUE(b.header.units_in_file);
  EXPECT_DOUBLE_EQ(b.header.units.length_cm, 3.085678e24);
  EXPECT_DOUBLE_EQ(b.header.units.velocity_cm_per_s, 1e5);
  EXPECT_FALSE(b.header.has_cosmology);
}
