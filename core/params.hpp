// Typed, self-documenting run-time parameters read from YAML (`Section: key: value`).
//
// Every executable declares the parameters it understands (name, type, default, unit,
// meaning); the same table checks the file, answers --help-params and is written back
// beside the outputs and into each HDF5 file's /Parameters group.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace protogal {

enum class ParamType { real, integer, boolean, string };

struct ParamSpec {
  std::string section;
  std::string key;
  ParamType type = ParamType::real;
  /// Default value as YAML text; std::nullopt makes the parameter required.
  std::optional<std::string> default_value;
  std::string unit;  ///< "" for dimensionless or not applicable
  std::string doc;
  std::optional<double> min;  ///< inclusive bounds for numbers
  std::optional<double> max;
  std::vector<std::string> choices;  ///< allowed values for strings (empty: any)
};

using ParamValue = std::variant<double, long long, bool, std::string>;

class Parameters {
 public:
  /// Registers a parameter; declaring the same name twice is a programming error.
  void declare(ParamSpec spec);

  /// Reads a YAML file of sections of scalars. Values are checked by resolve().
  void read_file(const std::string& path);
  /// Applies one "Section:key=value" assignment from the command line.
  void set_override(const std::string& assignment);
  /// Sets a value from code (e.g. a pipeline helper); checked by resolve().
  void set(const std::string& section, const std::string& key, const std::string& value,
           const std::string& origin = "program");

  /// Checks every value: unknown keys, missing required keys, types and bounds.
  /// Throws InputError naming the file, the key and what was expected.
  void resolve();

  double real(const std::string& section, const std::string& key) const;
  long long integer(const std::string& section, const std::string& key) const;
  bool boolean(const std::string& section, const std::string& key) const;
  const std::string& string(const std::string& section, const std::string& key) const;
  bool is_declared(const std::string& section, const std::string& key) const;
  /// True when no key of `section` was set by the file or the command line.
  bool section_is_default(const std::string& section) const;

  struct Entry {
    ParamSpec spec;
    ParamValue value;
    std::string origin;  ///< "default", "file.yml:LINE" or "command line"
  };
  /// All resolved parameters, sorted by section then key.
  std::vector<Entry> entries() const;

  /// The values in use as YAML, each key commented with its unit and meaning.
  std::string to_yaml() const;
  /// The table of declared parameters (for --help-params).
  std::string describe() const;
  /// Writes to_yaml() to `path` atomically.
  void write_used(const std::string& path) const;

  const std::string& source_file() const { return source_file_; }

 private:
  struct Raw {
    std::string text;
    std::string origin;
  };
  static std::string name(const std::string& section, const std::string& key) {
    return section + ":" + key;
  }
  const ParamValue& lookup(const std::string& section, const std::string& key, ParamType want) const;

  std::map<std::string, ParamSpec> specs_;
  std::map<std::string, Raw> raw_;
  std::map<std::string, ParamValue> values_;
  std::map<std::string, std::string> origins_;
  std::string source_file_;
  bool resolved_ = false;
};

/// Formats a ParamValue as YAML text (reals with full precision).
std::string param_value_to_string(const ParamValue& v);

}  // namespace protogal
