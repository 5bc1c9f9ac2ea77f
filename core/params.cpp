#include "params.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "atomic_file.hpp"
#include "error.hpp"

namespace protogal {

namespace {

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::real: return "a real number";
    case ParamType::integer: return "an integer";
    case ParamType::boolean: return "true or false";
    case ParamType::string: return "a string";
  }
  return "?";
}

std::optional<double> parse_real(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> parse_integer(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno == 0 && end == s.c_str() + s.size()) return v;
  // Accept integral reals such as 1e5, which people write for particle numbers.
  const auto r = parse_real(s);
  if (r && std::floor(*r) == *r && std::fabs(*r) < 9.0e18) return static_cast<long long>(*r);
  return std::nullopt;
}

std::optional<bool> parse_boolean(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true" || s == "yes" || s == "on" || s == "1") return true;
  if (s == "false" || s == "no" || s == "off" || s == "0") return false;
  return std::nullopt;
}

std::string where(const std::string& origin, const std::string& name) {
  return origin + ": " + name;
}

}  // namespace

std::string param_value_to_string(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) {
    std::ostringstream os;
    os.precision(17);
    os << *d;
    std::string s = os.str();
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  if (const auto* i = std::get_if<long long>(&v)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

void Parameters::declare(ParamSpec spec) {
  const std::string n = name(spec.section, spec.key);
  if (specs_.count(n)) throw std::logic_error("parameter declared twice: " + n);
  specs_.emplace(n, std::move(spec));
  resolved_ = false;
}

bool Parameters::is_declared(const std::string& section, const std::string& key) const {
  return specs_.count(name(section, key)) > 0;
}

void Parameters::read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read parameter file '" + path + "'");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  source_file_ = path;
  if (root.IsNull()) return;  // an empty file means "all defaults"
  if (!root.IsMap())
    throw InputError(path + ": expected a map of sections (Section: key: value)");
  // Section names and keys must be plain scalars: a YAML complex key (`? [a, b]`) is
  // refused with its position, like any other malformed line.
  auto scalar_name = [&](const YAML::Node& n, const char* what) {
    if (!n.IsScalar())
      throw InputError(path + ":" + std::to_string(n.Mark().line + 1) + ": a " + what + " must be a plain name");
    return n.Scalar();
  };
  for (const auto& sec : root) {
    const std::string section = scalar_name(sec.first, "section");
    const int sline = sec.first.Mark().line + 1;
    if (!sec.second.IsMap())
      throw InputError(path + ":" + std::to_string(sline) + ": section '" + section +
                       "' must be a map of key: value");
    for (const auto& kv : sec.second) {
      const std::string key = scalar_name(kv.first, "key");
      const std::string origin = path + ":" + std::to_string(kv.first.Mark().line + 1);
      if (!kv.second.IsScalar())
        throw InputError(where(origin, name(section, key)) + ": expected a scalar value");
      raw_[name(section, key)] = Raw{kv.second.Scalar(), origin};
    }
  }
  resolved_ = false;
}

void Parameters::set_override(const std::string& assignment) {
  const auto colon = assignment.find(':');
  const auto eq = assignment.find('=');
  if (colon == std::string::npos || eq == std::string::npos || eq < colon || colon == 0 ||
      eq == colon + 1)
    throw InputError("command line: override '" + assignment +
                     "' must have the form Section:key=value");
  set(assignment.substr(0, colon), assignment.substr(colon + 1, eq - colon - 1),
      assignment.substr(eq + 1), "command line");
}

void Parameters::set(const std::string& section, const std::string& key, const std::string& value,
                     const std::string& origin) {
  raw_[name(section, key)] = Raw{value, origin};
  resolved_ = false;
}

void Parameters::resolve() {
  values_.clear();
  origins_.clear();
  for (const auto& [n, raw] : raw_) {
    if (!specs_.count(n)) {
      // Suggest the declared keys of the same section, so a typo is easy to fix.
      const std::string section = n.substr(0, n.find(':'));
      std::string known;
      for (const auto& [sn, spec] : specs_)
        if (spec.section == section) known += (known.empty() ? "" : ", ") + spec.key;
      throw InputError(where(raw.origin, n) + ": unknown parameter" +
                       (known.empty() ? " (no section '" + section + "' here)"
                                      : " (known keys of " + section + ": " + known + ")"));
    }
  }
  for (const auto& [n, spec] : specs_) {
    const auto it = raw_.find(n);
    std::string text, origin;
    if (it != raw_.end()) {
      text = it->second.text;
      origin = it->second.origin;
    } else if (spec.default_value) {
      text = *spec.default_value;
      origin = "default";
    } else {
      throw InputError((source_file_.empty() ? std::string("parameters") : source_file_) +
                       ": missing required parameter " + n + " (" + type_name(spec.type) +
                       (spec.unit.empty() ? "" : ", in " + spec.unit) + ": " + spec.doc + ")");
    }
    const std::string bad = where(origin, n) + ": expected " + type_name(spec.type) + ", got '" + text + "'";
    ParamValue v;
    double numeric = 0;
    bool is_number = false;
    switch (spec.type) {
      case ParamType::real: {
        auto r = parse_real(text);
        if (!r) throw InputError(bad);
        v = *r;
        numeric = *r;
        is_number = true;
        break;
      }
      case ParamType::integer: {
        auto r = parse_integer(text);
        if (!r) throw InputError(bad);
        v = *r;
        numeric = static_cast<double>(*r);
        is_number = true;
        break;
      }
      case ParamType::boolean: {
        auto r = parse_boolean(text);
        if (!r) throw InputError(bad);
        v = *r;
        break;
      }
      case ParamType::string: {
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
          std::string list;
          for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
          throw InputError(where(origin, n) + ": expected one of " + list + ", got '" + text + "'");
        }
        v = text;
        break;
      }
    }
    if (is_number) {
      const bool low = spec.min && numeric < *spec.min;
      const bool high = spec.max && numeric > *spec.max;
      if (low || high) {
        std::ostringstream os;
        os.precision(10);
        os << where(origin, n) << ": value " << text << " out of range, expected ";
        if (spec.min && spec.max)
          os << *spec.min << " <= value <= " << *spec.max;
        else if (spec.min)
          os << "value >= " << *spec.min;
        else
          os << "value <= " << *spec.max;
        throw InputError(os.str());
      }
    }
    values_[n] = v;
    origins_[n] = origin;
  }
  resolved_ = true;
}

const ParamValue& Parameters::lookup(const std::string& section, const std::string& key,
                                     ParamType want) const {
  const std::string n = name(section, key);
  const auto s = specs_.find(n);
  if (s == specs_.end()) throw std::logic_error("parameter not declared: " + n);
  if (s->second.type != want) throw std::logic_error("parameter read with the wrong type: " + n);
  if (!resolved_) throw std::logic_error("parameters read before resolve(): " + n);
  return values_.at(n);
}

double Parameters::real(const std::string& s, const std::string& k) const {
  return std::get<double>(lookup(s, k, ParamType::real));
}
long long Parameters::integer(const std::string& s, const std::string& k) const {
  return std::get<long long>(lookup(s, k, ParamType::integer));
}
bool Parameters::boolean(const std::string& s, const std::string& k) const {
  return std::get<bool>(lookup(s, k, ParamType::boolean));
}
const std::string& Parameters::string(const std::string& s, const std::string& k) const {
  return std::get<std::string>(lookup(s, k, ParamType::string));
}

bool Parameters::section_is_default(const std::string& section) const {
  for (const auto& [n, origin] : origins_)
    if (specs_.at(n).section == section && origin != "default") return false;
  return true;
}

std::vector<Parameters::Entry> Parameters::entries() const {
  std::vector<Entry> out;
  for (const auto& [n, spec] : specs_) {
    const auto v = values_.find(n);
    if (v == values_.end()) continue;
    out.push_back(Entry{spec, v->second, origins_.at(n)});
  }
  return out;
}

std::string Parameters::to_yaml() const {
  std::ostringstream os;
  os << "# parameters used by this run (value, then # unit: meaning [origin])\n";
  std::string section;
  for (const auto& e : entries()) {
    if (e.spec.section != section) {
      section = e.spec.section;
      os << section << ":\n";
    }
    std::string text = param_value_to_string(e.value);
    if (e.spec.type == ParamType::string) {
      YAML::Emitter em;
      em << YAML::DoubleQuoted << text;
      text = em.c_str();
    }
    os << "  " << e.spec.key << ": " << text << "  # "
       << (e.spec.unit.empty() ? "" : "[" + e.spec.unit + "] ") << e.spec.doc << " [" << e.origin
       << "]\n";
  }
  return os.str();
}

std::string Parameters::describe() const {
  std::ostringstream os;
  std::string section;
  for (const auto& [n, spec] : specs_) {
    if (spec.section != section) {
      section = spec.section;
      os << section << ":\n";
    }
    os << "  " << spec.key << " (" << type_name(spec.type)
       << (spec.unit.empty() ? "" : ", " + spec.unit) << "; "
       << (spec.default_value ? "default " + *spec.default_value : std::string("required"));
    if (spec.min || spec.max) {
      os << "; range ";
      if (spec.min) os << *spec.min << " <= ";
      os << "value";
      if (spec.max) os << " <= " << *spec.max;
    }
    if (!spec.choices.empty()) {
      os << "; one of";
      for (const auto& c : spec.choices) os << " " << c;
    }
    os << ")\n      " << spec.doc << "\n";
  }
  return os.str();
}

void Parameters::write_used(const std::string& path) const {
  write_text_atomically(path, to_yaml());
}

}  // namespace protogal
