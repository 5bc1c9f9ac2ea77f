// Parameters: typed YAML with defaults, refusal of unknown/missing/mistyped keys, overrides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "error.hpp"
#include "params.hpp"

using namespace protogal;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "protogal_test_params";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

Parameters declared() {
  Parameters p;
  p.declare({.section = "Gravity", .key = "theta", .type = ParamType::real, .default_value = "0.5", .min = 0.0, .max = 1.5});
  p.declare({.section = "King", .key = "N", .type = ParamType::integer, .default_value = "4096", .min = 1.0});
  p.declare({.section = "Run", .key = "name", .type = ParamType::string});
  p.declare({.section = "Run", .key = "fast", .type = ParamType::boolean, .default_value = "false"});
  p.declare({.section = "Run", .key = "mode", .type = ParamType::string, .default_value = "a", .choices = {"a", "b"}});
  return p;
}

std::string error_of(Parameters& p) {
  try {
    p.resolve();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Params, DefaultsAndFileValues) {
  Parameters p = declared();
  p.read_file(write_temp("ok.yml", "Run:\n  name: test\nKing:\n  N: 1e5\n"));
  p.resolve();
  EXPECT_EQ(p.real("Gravity", "theta"), 0.5);
  EXPECT_EQ(p.integer("King", "N"), 100000);  // integral reals are accepted for counts
  EXPECT_EQ(p.string("Run", "name"), "test");
  EXPECT_FALSE(p.boolean("Run", "fast"));
}

TEST(Params, OverridesWin) {
  Parameters p = declared();
  p.read_file(write_temp("ov.yml", "Run:\n  name: test\nGravity:\n  theta: 0.7\n"));
  p.set_override("Gravity:theta=1.0");
  p.set_override("Run:fast=yes");
  p.resolve();
  EXPECT_EQ(p.real("Gravity", "theta"), 1.0);
  EXPECT_TRUE(p.boolean("Run", "fast"));
}

TEST(Params, UnknownKeyNamesFileLineAndKnownKeys) {
  Parameters p = declared();
  const std::string f = write_temp("unknown.yml", "Run:\n  name: x\nGravity:\n  tehta: 0.7\n");
  p.read_file(f);
  const std::string e = error_of(p);
  EXPECT_NE(e.find(f + ":4"), std::string::npos) << e;
  EXPECT_NE(e.find("Gravity:tehta"), std::string::npos) << e;
  EXPECT_NE(e.find("theta"), std::string::npos) << e;
}

TEST(Params, MissingRequiredKey) {
  Parameters p = declared();
  p.read_file(write_temp("missing.yml", "Gravity:\n  theta: 0.7\n"));
  const std::string e = error_of(p);
  EXPECT_NE(e.find("missing required parameter Run:name"), std::string::npos) << e;
}

TEST(Params, WrongTypeAndRange) {
  {
    Parameters p = declared();
    p.read_file(write_temp("type.yml", "Run:\n  name: x\nKing:\n  N: many\n"));
    const std::string e = error_of(p);
    EXPECT_NE(e.find("King:N: expected an integer, got 'many'"), std::string::npos) << e;
  }
  {
    Parameters p = declared();
    p.read_file(write_temp("range.yml", "Run:\n  name: x\nKing:\n  N: -5\n"));
    const std::string e = error_of(p);
    EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  }
  {
    Parameters p = declared();
    p.read_file(write_temp("choice.yml", "Run:\n  name: x\n  mode: c\n"));
    const std::string e = error_of(p);
    EXPECT_NE(e.find("expected one of a, b"), std::string::npos) << e;
  }
}

TEST(Params, BadFilesAndOverrides) {
  Parameters p = declared();
  EXPECT_THROW(p.read_file("/nonexistent/params.yml"), InputError);
  EXPECT_THROW(p.read_file(write_temp("list.yml", "- a\n- b\n")), InputError);
  EXPECT_THROW(p.read_file(write_temp("bad.yml", "Run: [unclosed\n")), InputError);
  EXPECT_THROW(p.set_override("Gravity.theta=1"), InputError);
  EXPECT_THROW(p.set_override("Gravity:theta"), InputError);
}

TEST(Params, UsedValuesRoundTrip) {
  Parameters p = declared();
  p.set("Run", "name", "round trip");
  p.set("Gravity", "theta", "0.123456789012345678");
  p.resolve();
  const std::string f = write_temp("used.yml", p.to_yaml());
  Parameters q = declared();
  q.read_file(f);
  q.resolve();
  EXPECT_EQ(q.real("Gravity", "theta"), p.real("Gravity", "theta"));  // bit-exact through text
  EXPECT_EQ(q.string("Run", "name"), "round trip");
  EXPECT_EQ(q.integer("King", "N"), 4096);
}
