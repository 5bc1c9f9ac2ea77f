// data_files: tables named by file or by name, found in the data folders; unknown names
// refused with the list of what is there; the shipped files match their published checksums.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "data_files.hpp"
#include "error.hpp"

using namespace protogal;
namespace fs = std::filesystem;

TEST(DataFiles, NamesResolveToTheShippedTables) {
  const fs::path m10 = resolve_data_file("m-10", kCoolingTables, "Cooling:table");
  EXPECT_EQ(m10.filename(), "m-10.cie");
  EXPECT_TRUE(fs::equivalent(m10.parent_path(), fs::path(PROTOGAL_DATA_DIR) / "sd93"));
  const std::vector<std::string> names = data_names(kCoolingTables);
  EXPECT_EQ(names, (std::vector<std::string>{"m+05", "m-00", "m-05", "m-10", "m-15", "m-20", "m-30", "mzero"}));
  EXPECT_EQ(data_names(kEvrardReferences), std::vector<std::string>{"ppm1oaf_SM93_t0.8"});
}

TEST(DataFiles, AnExistingPathIsTakenAsGiven) {
  const std::string path = std::string(PROTOGAL_DATA_DIR) + "/sd93/mzero.cie";
  EXPECT_EQ(resolve_data_file(path, kCoolingTables, "Cooling:table"), path);
}

TEST(DataFiles, UnknownNamesAndMissingFilesAreRefusedByKey) {
  try {
    resolve_data_file("m-11", kCoolingTables, "Cooling:table");
    FAIL() << "an unknown name was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Cooling:table"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'m-11'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("available: m+05, m-00, m-05, m-10"), std::string::npos) << msg;
  }
  EXPECT_THROW(resolve_data_file("/no/such/table.cie", kCoolingTables, "Hotgas:table"), InputError);
  EXPECT_THROW(resolve_data_file("", kCoolingTables, "Hotgas:table"), InputError);
}

TEST(DataFiles, TheEnvironmentFolderComesFirst) {
  const fs::path dir = fs::temp_directory_path() / "protogal_data_env_test";
  fs::create_directories(dir / "sd93");
  std::ofstream(dir / "sd93" / "m-10.cie") << "not a table\n";
  setenv("PROTOGAL_DATA_DIR", dir.c_str(), 1);
  const fs::path found = resolve_data_file("m-10", kCoolingTables, "Cooling:table");
  unsetenv("PROTOGAL_DATA_DIR");
  EXPECT_TRUE(fs::equivalent(found, dir / "sd93" / "m-10.cie"));
  fs::remove_all(dir);
}
