// Scene loader: YAML -> SceneConfig with strict validation.
//
// Layout of this file:
//   1. Messages: number/range formatting and the error helper.
//   2. Value / MapReader: a YAML node plus its key path; MapReader records which keys were asked
//      for, so finish() can report every other key as unknown (with the allowed list).
//   3. Overrides (--set key.path=value) applied to the YAML tree.
//   4. One read_* function per config struct (range checks local to one struct live there).
//   5. Whole-scene checks (material pairs, explicit spheres in the domain and not overlapping).
#include "soil_dem/scene/scene_loader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "soil_dem/core/types.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/generate/sample_preparation.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/scene/model_reduction.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::scene {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// 1. Messages
// ---------------------------------------------------------------------------------------------

// Shortest "%g" form that reads back to the same double (1e-05, 0.5, 2600, 0.1), at most 12
// significant digits so derived limits print as 0.0005 rather than 0.0004999999999999996.
std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::size_t length = 0;
  for (int precision = 6; precision <= 12; ++precision) {  // locale-independent %.*g
    length = static_cast<std::size_t>(
        std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision).ptr - buf);
    double back = 0;
    std::from_chars(buf, buf + length, back);
    if (back == v) break;
  }
  return std::string(buf, length);
}

std::string format_vec3(const Vec3Config& v) {
  return "(" + format_number(v.x) + ", " + format_number(v.y) + ", " + format_number(v.z) + ")";
}

// An interval of allowed values; infinite ends are always shown open.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = true, hi_open = true;

  static Range any() { return {}; }
  static Range greater(double lo) { return {lo, kInf, true, true}; }
  static Range at_least(double lo) { return {lo, kInf, false, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

  bool contains(double v) const {
    const bool above = lo_open ? v > lo : v >= lo;
    const bool below = hi_open ? v < hi : v <= hi;
    return above && below;
  }
  std::string str() const {
    const bool lo_o = lo_open || std::isinf(lo);
    const bool hi_o = hi_open || std::isinf(hi);
    return std::string(lo_o ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
           (hi_o ? ")" : "]");
  }
};

std::string join_path(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

[[noreturn]] void throw_error(const std::string& source, const std::string& path,
                              const std::string& message) {
  std::string text = source;
  if (!path.empty()) text += ": " + path;
  throw Error(text + ": " + message);
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Undefined: break;
  }
  return "nothing";
}

std::string join_quoted(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += "'" + names[i] + "'";
  }
  return out;
}

std::string join_plain(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i > 0 ? ", " : "") + names[i];
  return out;
}

// Levenshtein distance, for "is 'spacng' a misspelling?" hints on missing required keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Text -> number without locale dependence. Accepts YAML's .inf / .nan spellings so that they
// can be rejected with a clear message.
std::optional<double> parse_double(std::string text) {
  if (text.empty()) return std::nullopt;
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".inf" || lower == "+.inf") return kInf;
  if (lower == "-.inf") return -kInf;
  if (lower == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (text[0] == '+') text.erase(0, 1);
  double value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string text) {
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec == std::errc() && result.ptr == end) return value;
  // Also accept integral floating forms such as 1e3.
  const auto d = parse_double(text);
  if (d && std::isfinite(*d) && std::floor(*d) == *d && std::fabs(*d) < 9.0e18) {
    return static_cast<long long>(*d);
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// 2. Value and MapReader
// ---------------------------------------------------------------------------------------------

// A YAML node together with where it is (source name + key path), for messages.
class Value {
 public:
  Value(YAML::Node node, std::string path, const std::string* source)
      : node_(std::move(node)), path_(std::move(path)), source_(source) {}

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }
  Value child(const YAML::Node& node, const std::string& key) const {
    return Value(node, join_path(path_, key), source_);
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw_error(*source_, path_, message);
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail("expected " + what + ", got " + describe(node_));
  }
  void check_range(double v, const Range& range, const std::string& note = "") const {
    if (range.contains(v)) return;
    fail("value " + format_number(v) + " is out of range " + range.str() +
         (note.empty() ? "" : " (" + note + ")"));
  }

  double number(const Range& range = Range::any()) const {
    if (!node_.IsScalar()) expected("a number");
    const auto v = parse_double(node_.Scalar());
    if (!v) expected("a number");
    if (!std::isfinite(*v)) expected("a finite number");
    check_range(*v, range);
    return *v;
  }

  long long integer(const Range& range = Range::any()) const {
    if (!node_.IsScalar()) expected("an integer");
    const auto v = parse_integer(node_.Scalar());
    if (!v) expected("an integer");
    check_range(static_cast<double>(*v), range);
    return *v;
  }

  bool boolean() const {
    if (node_.IsScalar()) {
      const std::string& s = node_.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    expected("true or false");
  }

  std::string string() const {
    if (!node_.IsScalar()) expected("a string");
    return node_.Scalar();
  }

  std::string name() const {
    std::string s = string();
    if (s.empty()) fail("name must not be empty");
    return s;
  }

  // One of a fixed set of words, e.g. normal: hertz.
  template <class E>
  E choice(const std::vector<std::pair<std::string, E>>& choices) const {
    const std::string s = string();
    std::vector<std::string> names;
    for (const auto& [word, value] : choices) {
      if (word == s) return value;
      names.push_back(word);
    }
    fail("unknown value '" + s + "' (allowed: " + join_plain(names) + ")");
  }

  std::vector<Value> list() const {
    if (!node_.IsSequence()) expected("a list");
    std::vector<Value> items;
    items.reserve(node_.size());
    for (std::size_t i = 0; i < node_.size(); ++i) {
      items.push_back(child(node_[i], std::to_string(i)));
    }
    return items;
  }
  std::vector<Value> non_empty_list() const {
    auto items = list();
    if (items.empty()) fail("list must not be empty");
    return items;
  }
  std::vector<Value> list_of_size(std::size_t n, const std::string& what) const {
    if (!node_.IsSequence()) expected(what);
    if (node_.size() != n) fail("expected " + what + ", got " + std::to_string(node_.size()) +
                                (node_.size() == 1 ? " item" : " items"));
    return list();
  }

  Vec3Config vec3() const {
    const auto items = list_of_size(3, "a list of 3 numbers");
    return {items[0].number(), items[1].number(), items[2].number()};
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string* source_;
};

// A map node. Every key a read function asks for (present or not) becomes "known"; finish()
// rejects keys that were never asked for and lists the known ones in the order they were asked.
class MapReader {
 public:
  explicit MapReader(const Value& value) : value_(value) {
    const YAML::Node& node = value.node();
    if (!node.IsMap()) value.expected("a map");
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar()) value.fail("map keys must be plain words, got " + describe(it->first));
      const std::string key = it->first.Scalar();
      for (const auto& entry : entries_) {
        if (entry.first == key) value.child(it->second, key).fail("duplicate key");
      }
      entries_.emplace_back(key, it->second);
    }
  }

  const Value& value() const { return value_; }
  std::string path_of(const std::string& key) const { return join_path(value_.path(), key); }

  std::optional<Value> find(const std::string& key) {
    note_known(key);
    for (const auto& entry : entries_) {
      if (entry.first == key) return value_.child(entry.second, key);
    }
    return std::nullopt;
  }
  bool has(const std::string& key) { return find(key).has_value(); }

  Value get(const std::string& key) {
    if (auto v = find(key)) return *v;
    std::string hint;
    for (const auto& entry : entries_) {
      if (!is_known(entry.first) && edit_distance(entry.first, key) <= 2) {
        hint = " (is '" + entry.first + "' a misspelling?)";
        break;
      }
    }
    throw_error(value_.source(), path_of(key), "missing required key" + hint);
  }

  // Conveniences: required (no default) and optional (with default) scalars.
  double number(const std::string& key, const Range& range) { return get(key).number(range); }
  double number_or(const std::string& key, double fallback, const Range& range) {
    const auto v = find(key);
    return v ? v->number(range) : fallback;
  }
  long long integer_or(const std::string& key, long long fallback, const Range& range) {
    const auto v = find(key);
    return v ? v->integer(range) : fallback;
  }
  bool boolean_or(const std::string& key, bool fallback) {
    const auto v = find(key);
    return v ? v->boolean() : fallback;
  }
  std::string string_or(const std::string& key, const std::string& fallback) {
    const auto v = find(key);
    return v ? v->string() : fallback;
  }
  Vec3Config vec3_or(const std::string& key, const Vec3Config& fallback) {
    const auto v = find(key);
    return v ? v->vec3() : fallback;
  }

  // Names which of the alternative keys is present. required: exactly one; otherwise at most one
  // (returns "" when none is present).
  std::string one_of(const std::vector<std::string>& keys, bool required = true) {
    std::vector<std::string> present;
    for (const auto& key : keys) {
      if (has(key)) present.push_back(key);
    }
    if (present.size() == 1) return present[0];
    if (present.empty() && !required) return "";
    if (required) value_.fail("exactly one of " + join_quoted(keys) + " is required");
    value_.fail("at most one of " + join_quoted(keys) + " may be given, got " + join_quoted(present));
  }

  void finish() const {
    for (const auto& entry : entries_) {
      if (!is_known(entry.first)) {
        throw_error(value_.source(), path_of(entry.first),
                    "unknown key (allowed: " + join_plain(known_) + ")");
      }
    }
  }

 private:
  bool is_known(const std::string& key) const {
    return std::find(known_.begin(), known_.end(), key) != known_.end();
  }
  void note_known(const std::string& key) {
    if (!is_known(key)) known_.push_back(key);
  }

  Value value_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
  std::vector<std::string> known_;
};

// ---------------------------------------------------------------------------------------------
// 3. Overrides
// ---------------------------------------------------------------------------------------------

struct Override {
  std::string text;  // as given, for messages
  std::vector<std::string> path;
  YAML::Node value;
};

Override parse_override(const std::string& text, const std::string& source) {
  const std::string where = "override '" + text + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw_error(source, "", where + ": expected key.path=value");
  }
  Override o;
  o.text = text;
  std::stringstream keys(text.substr(0, eq));
  std::string part;
  while (std::getline(keys, part, '.')) {
    if (part.empty()) throw_error(source, "", where + ": empty component in key path");
    o.path.push_back(part);
  }
  if (text[eq - 1] == '.') throw_error(source, "", where + ": empty component in key path");
  try {
    o.value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw_error(source, "", where + ": malformed YAML value: " + e.msg);
  }
  if (!o.value.IsDefined() || o.value.IsNull()) o.value = YAML::Node(YAML::NodeType::Null);
  return o;
}

std::string prefix_path(const std::vector<std::string>& parts, std::size_t n) {
  std::string p;
  for (std::size_t i = 0; i < n; ++i) p = join_path(p, parts[i]);
  return p;
}

// Recursive on purpose: re-binding a yaml-cpp Node variable while walking (node = node[key])
// would overwrite the tree.
void set_override(YAML::Node node, const Override& o, std::size_t depth, const std::string& source) {
  const std::string& key = o.path[depth];
  const std::string here = prefix_path(o.path, depth + 1);
  const std::string where = "override '" + o.text + "'";
  const bool last = depth + 1 == o.path.size();

  if (node.IsSequence()) {
    const bool digits = std::all_of(key.begin(), key.end(), [](unsigned char c) { return std::isdigit(c); });
    if (!digits || key.size() > 9) {
      throw_error(source, "", where + ": " + here + ": '" + key + "' is not a list index");
    }
    const std::size_t index = std::stoul(key);
    if (index >= node.size()) {
      throw_error(source, "", where + ": " + here + ": index " + key + " is out of range (list has " +
                                  std::to_string(node.size()) + " entries)");
    }
    if (last) {
      node[index] = o.value;
    } else {
      set_override(node[index], o, depth + 1, source);
    }
    return;
  }
  if (node.IsMap() || node.IsNull()) {
    if (last) {
      node[key] = o.value;
      return;
    }
    bool exists = false;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key && !it->second.IsNull()) exists = true;
    }
    if (!exists) node[key] = YAML::Node(YAML::NodeType::Map);
    set_override(node[key], o, depth + 1, source);
    return;
  }
  throw_error(source, "", where + ": " + prefix_path(o.path, depth) + " is a single value, it has no key '" +
                              key + "'");
}

void apply_override(YAML::Node& root, const std::string& text, const std::string& source) {
  const Override o = parse_override(text, source);
  set_override(root, o, 0, source);
}

// ---------------------------------------------------------------------------------------------
// 4. One reader per struct
// ---------------------------------------------------------------------------------------------

// Facts gathered while reading that the whole-scene checks need.
struct SphereRef {
  std::string path;
  Vec3Config position;
  double radius;
};
struct ParseState {
  std::vector<std::string> materials;            // defined names, in order
  std::vector<std::string> particle_materials;   // first-use order, unique
  std::vector<std::string> wall_materials;       // first-use order, unique
  std::vector<std::string> tool_materials;       // first-use order, unique
  std::string base_dir;                          // folder of the scene file ("" = current)
  std::vector<SphereRef> explicit_spheres;
};

void add_unique(std::vector<std::string>& list, const std::string& s) {
  if (std::find(list.begin(), list.end(), s) == list.end()) list.push_back(s);
}

std::string read_material_ref(const Value& v, const ParseState& state) {
  const std::string name = v.string();
  if (std::find(state.materials.begin(), state.materials.end(), name) == state.materials.end()) {
    v.fail("unknown material '" + name + "' (defined: " + join_plain(state.materials) + ")");
  }
  return name;
}

MaterialConfig read_material(const Value& v) {
  MapReader m(v);
  MaterialConfig c;
  c.name = m.get("name").name();
  c.density = m.number_or("density", c.density, Range::greater(0));
  c.youngs_modulus = m.number_or("youngs_modulus", c.youngs_modulus, Range::greater(0));
  c.poisson_ratio = m.number_or("poisson_ratio", c.poisson_ratio, Range::closed_open(0, 0.5));
  m.finish();
  return c;
}

std::vector<MaterialConfig> read_materials(const Value& v, ParseState& state) {
  std::vector<MaterialConfig> out;
  std::vector<std::string> paths;
  for (const Value& item : v.non_empty_list()) {
    MaterialConfig c = read_material(item);
    const auto dup = std::find(state.materials.begin(), state.materials.end(), c.name);
    if (dup != state.materials.end()) {
      throw_error(item.source(), join_path(item.path(), "name"),
                  "duplicate material name '" + c.name + "' (already used by " +
                      paths[static_cast<std::size_t>(dup - state.materials.begin())] + ")");
    }
    state.materials.push_back(c.name);
    paths.push_back(item.path());
    out.push_back(std::move(c));
  }
  return out;
}

const std::vector<std::pair<std::string, NormalLaw>> kNormalLaws = {
    {"linear", NormalLaw::linear}, {"scaled_linear", NormalLaw::scaled_linear}, {"hertz", NormalLaw::hertz}};

std::pair<std::string, std::string> sorted_pair(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

const std::vector<std::pair<std::string, CohesionModel>> kCohesionModels = {
    {"none", CohesionModel::none}, {"luding", CohesionModel::luding}, {"capillary", CohesionModel::capillary}};

// cohesion: {model: luding | capillary, ...}; the pair's normal law is already known.
CohesionConfig read_cohesion(const Value& v, const InteractionConfig& ic) {
  MapReader m(v);
  CohesionConfig c;
  c.model = m.get("model").choice(kCohesionModels);
  if (c.model == CohesionModel::luding) {
    if (ic.normal != NormalLaw::linear)
      m.get("model").fail("luding needs normal: linear (its normal_stiffness is the loading stiffness k1)");
    const double k1 = ic.normal_stiffness;
    c.unloading_stiffness = m.number("unloading_stiffness", Range::greater(k1));
    c.cohesive_stiffness = m.number("cohesive_stiffness", Range::at_least(0));
    c.plastic_overlap_fraction = m.number_or("plastic_overlap_fraction", 0.05, Range::open_closed(0, 1));
  } else if (c.model == CohesionModel::capillary) {
    c.max_force = m.number("max_force", Range::greater(0));
    // A bridge that pulls at zero overlap must let go somewhere: without a rupture distance the
    // force would jump from f_c to 0 as the surfaces part.
    const auto rupture = m.find("rupture_distance");
    if (!rupture)
      throw_error(v.source(), m.path_of("rupture_distance"),
                  "missing required key: capillary cohesion attracts at zero overlap (max_force " +
                      format_number(c.max_force) + " N) and needs the gap at which the bridge breaks");
    c.rupture_distance = rupture->number(Range::greater(0));
  }
  m.finish();
  return c;
}

BondConfig read_bond(const Value& v) {
  MapReader m(v);
  BondConfig b;
  b.gap = m.number("gap", Range::at_least(0));
  b.normal_stiffness = m.number("normal_stiffness", Range::greater(0));
  b.shear_stiffness = m.number("shear_stiffness", Range::greater(0));
  b.radius_multiplier = m.number_or("radius_multiplier", b.radius_multiplier, Range::open_closed(0, 1));
  b.tensile_strength = m.number("tensile_strength", Range::greater(0));
  b.shear_strength = m.number("shear_strength", Range::greater(0));
  m.finish();
  return b;
}

InteractionConfig read_interaction(const Value& v, const ParseState& state) {
  MapReader m(v);
  InteractionConfig c;
  const auto names = m.get("materials").list_of_size(2, "a list of 2 material names");
  c.material_a = read_material_ref(names[0], state);
  c.material_b = read_material_ref(names[1], state);
  if (const auto law = m.find("normal")) c.normal = law->choice(kNormalLaws);

  const auto only_for = [&](const std::string& key, NormalLaw law, const std::string& law_name) {
    const auto given = m.find(key);
    if (given && c.normal != law) given->fail("only allowed with normal: " + law_name);
    return given;
  };
  const auto kn = only_for("normal_stiffness", NormalLaw::linear, "linear");
  const auto kt = only_for("tangential_stiffness", NormalLaw::linear, "linear");
  const auto ratio = only_for("tangential_stiffness_ratio", NormalLaw::scaled_linear, "scaled_linear");
  if (c.normal == NormalLaw::linear) {
    c.normal_stiffness = (kn ? *kn : m.get("normal_stiffness")).number(Range::greater(0));
    c.tangential_stiffness = kt ? kt->number(Range::at_least(0)) : 2.0 / 7.0 * c.normal_stiffness;
  }
  if (ratio) c.tangential_stiffness_ratio = ratio->number(Range::closed(0, 10));

  c.restitution = m.number_or("restitution", c.restitution, Range::open_closed(0, 1));
  c.friction = m.number_or("friction", c.friction, Range::closed(0, 10));
  c.rolling_friction = m.number_or("rolling_friction", c.rolling_friction, Range::closed(0, 10));
  c.rolling_damping = m.number_or("rolling_damping", c.rolling_damping, Range::closed(0, 1));
  if (const auto coh = m.find("cohesion")) c.cohesion = read_cohesion(*coh, c);
  if (const auto bond = m.find("bond")) c.bond = read_bond(*bond);
  m.finish();
  return c;
}

std::vector<InteractionConfig> read_interactions(const Value& v, const ParseState& state) {
  std::vector<InteractionConfig> out;
  std::map<std::pair<std::string, std::string>, std::string> seen;  // pair -> path
  for (const Value& item : v.list()) {
    InteractionConfig c = read_interaction(item, state);
    const auto key = sorted_pair(c.material_a, c.material_b);
    const auto [it, inserted] = seen.emplace(key, item.path());
    if (!inserted) {
      throw_error(item.source(), join_path(item.path(), "materials"),
                  "duplicate pair (" + c.material_a + ", " + c.material_b + "), already defined by " +
                      it->second);
    }
    out.push_back(std::move(c));
  }
  return out;
}

// min/max pair with min < max on every axis (domain, box regions, box walls).
void read_min_max(MapReader& m, Vec3Config& min, Vec3Config& max) {
  min = m.get("min").vec3();
  const Value max_value = m.get("max");
  max = max_value.vec3();
  const double lo[3] = {min.x, min.y, min.z};
  const double hi[3] = {max.x, max.y, max.z};
  const auto items = max_value.list();
  for (std::size_t axis = 0; axis < 3; ++axis) {
    items[axis].check_range(hi[axis], Range::greater(lo[axis]), "max must exceed min on every axis");
  }
}

BoxRegion read_box_region(const Value& v) {
  MapReader m(v);
  BoxRegion r;
  read_min_max(m, r.min, r.max);
  m.finish();
  return r;
}

CylinderRegion read_cylinder_region(const Value& v) {
  MapReader m(v);
  CylinderRegion r;
  r.base_center = m.get("base_center").vec3();
  r.radius = m.number("radius", Range::greater(0));
  r.height = m.number("height", Range::greater(0));
  m.finish();
  return r;
}

Region read_region(const Value& v) {
  MapReader m(v);
  const std::string kind = m.one_of({"box", "cylinder"});
  Region r;
  if (kind == "box") {
    r = read_box_region(*m.find("box"));
  } else {
    r = read_cylinder_region(*m.find("cylinder"));
  }
  m.finish();
  return r;
}

UniformGrading read_uniform_grading(const Value& v) {
  MapReader m(v);
  UniformGrading g;
  g.min_diameter = m.number("min_diameter", Range::greater(0));
  const Value max_diameter = m.get("max_diameter");
  g.max_diameter = max_diameter.number();
  max_diameter.check_range(g.max_diameter, Range::at_least(g.min_diameter), "max_diameter >= min_diameter");
  m.finish();
  return g;
}

SieveGrading read_sieve_grading(const Value& v) {
  SieveGrading g;
  const auto points = v.list();
  if (points.size() < 2) {
    v.fail("expected at least 2 points [diameter, percent_passing], got " + std::to_string(points.size()));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto pair = points[i].list_of_size(2, "a point [diameter, percent_passing]");
    SievePoint p;
    if (i == 0) {
      p.diameter = pair[0].number(Range::greater(0));
      p.percent_passing = pair[1].number(Range::closed(0, 100));
    } else {
      const SievePoint& prev = g.points.back();
      p.diameter = pair[0].number();
      pair[0].check_range(p.diameter, Range::greater(prev.diameter), "diameters must increase strictly");
      p.percent_passing = pair[1].number();
      pair[1].check_range(p.percent_passing, Range::closed(prev.percent_passing, 100),
                          "percent passing must not decrease");
    }
    g.points.push_back(p);
  }
  const SievePoint& last = g.points.back();
  if (last.percent_passing != 100) {
    points.back().list()[1].check_range(last.percent_passing, Range::closed(100, 100),
                                        "the last point must have 100 percent passing");
  }
  return g;
}

Grading read_grading(const Value& v) {
  MapReader m(v);
  const std::string kind = m.one_of({"uniform", "sieve"});
  Grading g;
  if (kind == "uniform") {
    g = read_uniform_grading(*m.find("uniform"));
  } else {
    g = read_sieve_grading(*m.find("sieve"));
  }
  m.finish();
  return g;
}

ExplicitSphere read_sphere(const Value& v) {
  MapReader m(v);
  ExplicitSphere s;
  s.position = m.get("position").vec3();
  s.radius = m.number("radius", Range::greater(0));
  s.velocity = m.vec3_or("velocity", s.velocity);
  s.angular_velocity = m.vec3_or("angular_velocity", s.angular_velocity);
  s.fixed = m.boolean_or("fixed", s.fixed);
  m.finish();
  return s;
}

ExplicitParticles read_explicit(const Value& v, ParseState& state) {
  MapReader m(v);
  ExplicitParticles p;
  p.material = read_material_ref(m.get("material"), state);
  for (const Value& item : m.get("spheres").non_empty_list()) {
    p.spheres.push_back(read_sphere(item));
    state.explicit_spheres.push_back({item.path(), p.spheres.back().position, p.spheres.back().radius});
  }
  m.finish();
  return p;
}

LatticeParticles read_lattice(const Value& v, const ParseState& state) {
  MapReader m(v);
  LatticeParticles p;
  p.material = read_material_ref(m.get("material"), state);
  p.region = read_box_region(m.get("region"));
  p.radius = m.number("radius", Range::greater(0));
  // Derived limits allow a rounding-level excess, so spacing 0.011 / radius 0.005 admits jitter
  // 0.0005 although (0.011 - 0.01) / 2 evaluates to 0.0004999999999999996.
  const double slack = 1e-9 * p.radius;
  const Value spacing = m.get("spacing");
  p.spacing = spacing.number();
  if (p.spacing < 2 * p.radius - slack) {
    spacing.check_range(p.spacing, Range::at_least(2 * p.radius), "spacing >= 2 radius");
  }
  p.spacing = std::max(p.spacing, 2 * p.radius);
  if (const auto jitter = m.find("jitter")) {
    const double limit = (p.spacing - 2 * p.radius) / 2;
    p.jitter = jitter->number();
    if (p.jitter > limit + slack || p.jitter < 0) {
      jitter->check_range(p.jitter, Range::closed(0, limit), "jitter <= (spacing - 2 radius) / 2");
    }
    p.jitter = std::min(p.jitter, limit);
  }
  if (const auto counts = m.find("counts")) {
    const auto items = counts->list_of_size(3, "a list of 3 integers");
    std::array<int, 3> n{};
    for (int axis = 0; axis < 3; ++axis) {
      n[static_cast<std::size_t>(axis)] = static_cast<int>(items[static_cast<std::size_t>(axis)].integer(Range::closed(1, 1e9)));
    }
    p.counts = n;
  }
  m.finish();
  return p;
}

RandomParticles read_random(const Value& v, const ParseState& state) {
  MapReader m(v);
  RandomParticles p;
  p.material = read_material_ref(m.get("material"), state);
  p.region = read_region(m.get("region"));
  p.grading = read_grading(m.get("grading"));
  const std::string amount = m.one_of({"count", "solid_fraction"});
  if (amount == "count") {
    p.count = static_cast<long>(m.find("count")->integer(Range::at_least(1)));
  } else {
    p.solid_fraction = m.find("solid_fraction")->number(Range::open_closed(0, 0.6));
  }
  p.max_attempts_per_particle =
      static_cast<long>(m.integer_or("max_attempts_per_particle", p.max_attempts_per_particle, Range::at_least(1)));
  m.finish();
  return p;
}

// A clump template: a built-in name or a list of spheres in the clump frame. Coincident spheres
// (the same centre and radius) are rejected: they add nothing to the shape and usually are a typo.
ClumpParticles read_clumps(const Value& v, const ParseState& state) {
  MapReader m(v);
  ClumpParticles p;
  p.material = read_material_ref(m.get("material"), state);
  const Value tmpl = m.get("template");
  if (tmpl.node().IsScalar()) {
    p.template_name = tmpl.string();
    if (builtin_clump_template(p.template_name).spheres.empty())
      tmpl.fail("unknown template '" + p.template_name + "' (built in: " +
                join_plain(builtin_clump_template_names()) + "; or give {spheres: [...]})");
  } else {
    MapReader t(tmpl);
    const Value list = t.get("spheres");
    t.finish();
    const auto items = list.non_empty_list();
    for (const Value& item : items) {
      MapReader sm(item);
      ClumpSphereConfig sc;
      sc.centre = sm.get("centre").vec3();
      sc.radius = sm.number("radius", Range::greater(0));
      sm.finish();
      for (std::size_t k = 0; k < p.spheres.size(); ++k) {
        const ClumpSphereConfig& o = p.spheres[k];
        const double d = std::sqrt((o.centre.x - sc.centre.x) * (o.centre.x - sc.centre.x) +
                                   (o.centre.y - sc.centre.y) * (o.centre.y - sc.centre.y) +
                                   (o.centre.z - sc.centre.z) * (o.centre.z - sc.centre.z));
        if (d <= 1e-9 * std::max(o.radius, sc.radius))
          item.fail("sphere at " + format_vec3(sc.centre) + " coincides with sphere " + std::to_string(k) +
                    " of the template (same centre); a clump needs distinct sphere centres");
      }
      p.spheres.push_back(sc);
    }
  }
  p.scale = m.number_or("scale", p.scale, Range::greater(0));
  p.region = read_box_region(m.get("region"));
  p.count = static_cast<long>(m.get("count").integer(Range::at_least(1)));
  p.max_attempts_per_clump =
      static_cast<long>(m.integer_or("max_attempts_per_clump", p.max_attempts_per_clump, Range::at_least(1)));
  m.finish();
  return p;
}

ParticleSource read_particle_source(const Value& v, ParseState& state) {
  MapReader m(v);
  const std::string kind = m.one_of({"explicit", "lattice", "random", "clumps"});
  const Value body = *m.find(kind);
  m.finish();
  ParticleSource source;
  std::string material;
  if (kind == "explicit") {
    auto p = read_explicit(body, state);
    material = p.material;
    source = std::move(p);
  } else if (kind == "lattice") {
    auto p = read_lattice(body, state);
    material = p.material;
    source = std::move(p);
  } else if (kind == "random") {
    auto p = read_random(body, state);
    material = p.material;
    source = std::move(p);
  } else {
    auto p = read_clumps(body, state);
    material = p.material;
    source = std::move(p);
  }
  add_unique(state.particle_materials, material);
  return source;
}

Vec3Config read_direction(const Value& v) {
  Vec3Config d = v.vec3();
  const double norm = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  if (!(norm > 0) || !std::isfinite(norm)) v.fail("vector " + format_vec3(d) + " must be non-zero");
  return {d.x / norm, d.y / norm, d.z / norm};
}

const std::vector<std::pair<std::string, BoxFace>> kBoxFaces = {
    {"xmin", BoxFace::xmin}, {"xmax", BoxFace::xmax}, {"ymin", BoxFace::ymin},
    {"ymax", BoxFace::ymax}, {"zmin", BoxFace::zmin}, {"zmax", BoxFace::zmax}};

PlaneWall read_plane_wall(const Value& v) {
  MapReader m(v);
  PlaneWall w;
  w.point = m.get("point").vec3();
  w.normal = read_direction(m.get("normal"));
  m.finish();
  return w;
}

BoxWall read_box_wall(const Value& v) {
  MapReader m(v);
  BoxWall w;
  read_min_max(m, w.min, w.max);
  if (const auto faces = m.find("faces")) {
    for (const Value& item : faces->non_empty_list()) {
      const BoxFace f = item.choice(kBoxFaces);
      if (std::find(w.faces.begin(), w.faces.end(), f) != w.faces.end()) {
        item.fail("face '" + item.string() + "' is listed twice");
      }
      w.faces.push_back(f);
    }
  } else {
    for (const auto& [name, face] : kBoxFaces) w.faces.push_back(face);
  }
  m.finish();
  return w;
}

CylinderWall read_cylinder_wall(const Value& v) {
  MapReader m(v);
  CylinderWall w;
  w.axis_point = m.get("axis_point").vec3();
  w.axis_direction = read_direction(m.get("axis_direction"));
  w.radius = m.number("radius", Range::greater(0));
  m.finish();
  return w;
}

ServoMotion read_servo(const Value& v) {
  MapReader m(v);
  ServoMotion s;
  s.target_force = m.number("target_force", Range::any());
  s.gain = m.number("gain", Range::greater(0));
  s.max_speed = m.number("max_speed", Range::greater(0));
  m.finish();
  return s;
}

// `motion`: a translation law (velocity or servo), a rotation (angular_velocity), or both.
void read_motion(const Value& v, WallConfig& w) {
  MapReader m(v);
  const std::string kind = m.one_of({"velocity", "servo"}, /*required=*/false);
  if (kind == "velocity") {
    w.motion = VelocityMotion{m.find("velocity")->vec3()};
  } else if (kind == "servo") {
    w.motion = read_servo(*m.find("servo"));
  }
  if (const auto a = m.find("angular_velocity")) {
    w.angular_velocity = a->vec3();
    const Vec3 omega(w.angular_velocity.x, w.angular_velocity.y, w.angular_velocity.z);
    Vec3 axis = Vec3::Zero();
    if (const auto* p = std::get_if<PlaneWall>(&w.geometry)) axis = Vec3(p->normal.x, p->normal.y, p->normal.z);
    if (const auto* c = std::get_if<CylinderWall>(&w.geometry))
      axis = Vec3(c->axis_direction.x, c->axis_direction.y, c->axis_direction.z);
    // Only a turn about the normal (plane) or the axis (cylinder) leaves the surface in place.
    if (omega.squaredNorm() > 0 && (axis.squaredNorm() == 0 || omega.cross(axis.normalized()).norm() > 1e-9 * omega.norm()))
      a->fail(std::get_if<BoxWall>(&w.geometry)
                  ? "a box cannot rotate (allowed: a plane about its normal, a cylinder about its axis)"
                  : "must be parallel to the wall's " +
                        std::string(std::get_if<PlaneWall>(&w.geometry) ? "normal" : "axis_direction") +
                        " (a plane turns about its normal, a cylinder about its axis)");
  } else if (kind.empty()) {
    v.fail("needs at least one of 'velocity', 'servo', 'angular_velocity'");
  }
  m.finish();
}

WallConfig read_wall(const Value& v, ParseState& state) {
  MapReader m(v);
  WallConfig w;
  w.name = m.get("name").name();
  w.material = read_material_ref(m.get("material"), state);
  const std::string kind = m.one_of({"plane", "box", "cylinder"});
  if (kind == "plane") {
    w.geometry = read_plane_wall(*m.find("plane"));
  } else if (kind == "box") {
    w.geometry = read_box_wall(*m.find("box"));
  } else {
    w.geometry = read_cylinder_wall(*m.find("cylinder"));
  }
  if (const auto motion = m.find("motion")) read_motion(*motion, w);
  m.finish();
  add_unique(state.wall_materials, w.material);
  return w;
}

std::vector<WallConfig> read_walls(const Value& v, ParseState& state) {
  std::vector<WallConfig> out;
  for (const Value& item : v.list()) {
    WallConfig w = read_wall(item, state);
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i].name == w.name) {
        throw_error(item.source(), join_path(item.path(), "name"),
                    "duplicate wall name '" + w.name + "' (already used by " +
                        join_path(v.path(), std::to_string(i)) + ")");
      }
    }
    out.push_back(std::move(w));
  }
  return out;
}

// ---- tools ----------------------------------------------------------------------------------

std::string resolve_path(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return base_dir + "/" + path;
}

// A file name relative to the scene file, which must be readable.
std::string read_existing_file(const Value& v, const ParseState& state) {
  const std::string given = v.string();
  if (given.empty()) v.fail("file name must not be empty");
  const std::string path = resolve_path(state.base_dir, given);
  std::ifstream in(path, std::ios::binary);
  if (!in) v.fail("cannot open '" + path + "': " + std::strerror(errno));
  return path;
}

std::vector<double> read_numbers(const Value& v, std::size_t n, const std::string& what) {
  std::vector<double> out;
  for (const Value& item : v.list_of_size(n, "a list of " + std::to_string(n) + " " + what)) {
    out.push_back(item.number());
  }
  return out;
}

JointTrajectoryConfig read_joint_trajectory(const Value& v) {
  MapReader m(v);
  JointTrajectoryConfig t;
  const Value joints = m.get("joints");
  for (const Value& item : joints.non_empty_list()) {
    const std::string name = item.name();
    if (std::find(t.joints.begin(), t.joints.end(), name) != t.joints.end()) {
      item.fail("joint '" + name + "' is listed twice");
    }
    t.joints.push_back(name);
  }
  const std::size_t n = t.joints.size();
  const std::string numbers = n == 1 ? "number (one per joint)" : "numbers (one per joint)";
  for (const Value& item : m.get("points").non_empty_list()) {
    MapReader pm(item);
    TrajectoryPointConfig p;
    const Value time = pm.get("time_from_start");
    p.time_from_start = time.number(Range::at_least(0));
    if (!t.points.empty() && !(p.time_from_start > t.points.back().time_from_start)) {
      time.fail("time_from_start " + format_number(p.time_from_start) +
                " s must be greater than the previous waypoint's " +
                format_number(t.points.back().time_from_start) + " s (times must increase strictly)");
    }
    p.positions = read_numbers(pm.get("positions"), n, numbers);
    if (const auto x = pm.find("velocities")) p.velocities = read_numbers(*x, n, numbers);
    if (const auto x = pm.find("accelerations")) {
      if (p.velocities.empty()) x->fail("accelerations need velocities at the same waypoint");
      p.accelerations = read_numbers(*x, n, numbers);
    }
    pm.finish();
    t.points.push_back(std::move(p));
  }
  m.finish();
  return t;
}

ArcConfig read_arc(const Value& v) {
  MapReader m(v);
  ArcConfig a;
  const Value centre = m.get("centre");
  const auto c = centre.list_of_size(2, "a list of 2 numbers [x, z]");
  a.centre_x = c[0].number();
  a.centre_z = c[1].number();
  a.radius = m.number_or("radius", a.radius, Range::greater(0));
  a.start_angle = m.number("start_angle", Range::any());
  a.sweep = m.number_or("sweep", a.sweep, Range::any());
  if (a.sweep == 0) m.get("sweep").fail("sweep must not be 0");
  a.tip_speed = m.number_or("tip_speed", a.tip_speed, Range::greater(0));
  if (const auto p = m.find("pitch")) {
    a.pitch_follows_arc = p->choice<bool>({{"follow_arc", true}, {"fixed", false}});
  }
  a.pitch_offset = m.number_or("pitch_offset", a.pitch_offset, Range::any());
  a.sample_interval = m.number_or("sample_interval", a.sample_interval, Range::greater(0));
  a.start_time = m.number_or("start_time", a.start_time, Range::at_least(0));
  if (const auto seed = m.find("seed")) {
    MapReader sm(*seed);
    for (const Value& item : sm.get("joints").non_empty_list()) a.seed_joints.push_back(item.name());
    a.seed_positions = read_numbers(sm.get("positions"), a.seed_joints.size(), "numbers (one per joint)");
    sm.finish();
  }
  m.finish();
  return a;
}

// Loads the URDF (without meshes) to check the bucket link and the joints by name; builds the
// trajectory once to check it against the joint limits.
void check_robot(const RobotToolConfig& r, const Value& urdf_value,
                 const std::optional<Value>& traj_value) {
  tool::RobotModelOptions opt;
  opt.bucket_link = r.bucket_link;
  opt.tip_link = r.tip_link;
  opt.load_collision_mesh = false;
  std::optional<tool::RobotModel> model;
  try {
    model.emplace(tool::RobotModel::from_file(r.urdf, opt));
  } catch (const Error& e) {
    urdf_value.fail(e.what());
  }
  if (!r.trajectory) return;
  const JointTrajectoryConfig& t = *r.trajectory;
  const std::vector<std::string> known = model->joint_names();
  const Value joints = MapReader(*traj_value).get("joints");
  const auto items = joints.list();
  for (std::size_t j = 0; j < t.joints.size(); ++j) {
    if (std::find(known.begin(), known.end(), t.joints[j]) == known.end()) {
      items[j].fail("unknown joint '" + t.joints[j] + "' (joints of " + r.urdf + " from '" +
                    model->base_link() + "' to '" + model->bucket_link() + "': " + join_plain(known) + ")");
    }
  }
  tool::JointTrajectory jt;
  jt.joint_names = t.joints;
  for (const auto& p : t.points) jt.points.push_back({p.time_from_start, p.positions, p.velocities, p.accelerations});
  tool::JointState start;
  start.position = model->mid_configuration();
  for (std::size_t j = 0; j < t.joints.size(); ++j) {
    start.position[model->joint_index(t.joints[j])] = t.points.front().positions[j];
  }
  try {
    tool::Trajectory check(jt, model->joints(), start);
  } catch (const Error& e) {
    traj_value->fail(e.what());
  }
}

RobotToolConfig read_robot_tool(const Value& v, const ParseState& state) {
  MapReader m(v);
  RobotToolConfig r;
  const Value urdf = m.get("urdf");
  r.urdf = read_existing_file(urdf, state);
  if (const auto b = m.find("bucket_link")) r.bucket_link = b->name();
  if (const auto t = m.find("tip_link")) r.tip_link = t->name();
  const std::string kind = m.one_of({"trajectory", "arc"});
  std::optional<Value> traj;
  if (kind == "trajectory") {
    traj = m.find("trajectory");
    r.trajectory = read_joint_trajectory(*traj);
  } else {
    r.arc = read_arc(*m.find("arc"));
  }
  m.finish();
  check_robot(r, urdf, traj);
  return r;
}

MeshToolConfig read_mesh_tool(const Value& v, const ParseState& state) {
  MapReader m(v);
  MeshToolConfig t;
  t.file = read_existing_file(m.get("file"), state);
  if (const auto sc = m.find("scale")) {
    t.scale = sc->vec3();
    if (!(t.scale.x != 0 && t.scale.y != 0 && t.scale.z != 0)) sc->fail("scale components must be non-zero");
  }
  if (const auto mo = m.find("motion")) {
    MapReader mm(*mo);
    t.motion.velocity = mm.vec3_or("velocity", {});
    t.motion.angular_velocity = mm.vec3_or("angular_velocity", {});
    t.motion.origin = mm.vec3_or("origin", {});
    mm.finish();
  }
  m.finish();
  return t;
}

ToolConfig read_tool(const Value& v, ParseState& state) {
  MapReader m(v);
  ToolConfig t;
  t.name = m.get("name").name();
  t.material = read_material_ref(m.get("material"), state);
  t.sphero_radius = m.number_or("sphero_radius", t.sphero_radius, Range::greater(0));
  const std::string kind = m.one_of({"robot", "mesh"});
  if (kind == "robot") {
    t.source = read_robot_tool(*m.find("robot"), state);
  } else {
    t.source = read_mesh_tool(*m.find("mesh"), state);
  }
  if (const auto sp = m.find("strike_plane")) {
    MapReader sm(*sp);
    StrikePlaneConfig c;
    c.point = sm.get("point").vec3();
    c.normal = read_direction(sm.get("normal"));
    sm.finish();
    t.strike_plane = c;
  }
  if (const auto we = m.find("wear")) {
    MapReader wm(*we);
    t.wear.coefficient = wm.number_or("coefficient", t.wear.coefficient, Range::greater(0));
    t.wear.hardness = wm.number_or("hardness", t.wear.hardness, Range::greater(0));
    wm.finish();
  }
  if (const auto co = m.find("contact")) {
    MapReader cm(*co);
    t.contact.merge_angle =
        cm.number_or("merge_angle", t.contact.merge_angle, Range::closed_open(0, 0.5 * M_PI));
    if (const auto cu = cm.find("curvature"))
      t.contact.curvature = cu->choice(std::vector<std::pair<std::string, ToolCurvature>>{
          {"flat", ToolCurvature::flat}, {"rounded", ToolCurvature::rounded}});
    cm.finish();
  }
  m.finish();
  add_unique(state.tool_materials, t.material);
  return t;
}

std::vector<ToolConfig> read_tools(const Value& v, ParseState& state) {
  std::vector<ToolConfig> out;
  for (const Value& item : v.list()) {
    ToolConfig t = read_tool(item, state);
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i].name == t.name) {
        throw_error(item.source(), join_path(item.path(), "name"),
                    "duplicate tool name '" + t.name + "' (already used by " +
                        join_path(v.path(), std::to_string(i)) + ")");
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

DomainConfig read_domain(const Value& v) {
  MapReader m(v);
  DomainConfig d;
  read_min_max(m, d.min, d.max);
  m.finish();
  return d;
}

TimeStepConfig read_time_step(const Value& v, double default_fraction) {
  MapReader m(v);
  TimeStepConfig t;
  const std::string kind = m.one_of({"dt", "fraction_of_critical"}, /*required=*/false);
  if (kind == "dt") t.dt = m.find("dt")->number(Range::greater(0));
  if (kind == "fraction_of_critical") {
    t.fraction_of_critical = m.find("fraction_of_critical")->number(Range::open_closed(0, 1));
  }
  t.allow_unstable = m.boolean_or("allow_unstable", t.allow_unstable);
  m.finish();
  t.chosen = !kind.empty();
  if (!t.dt && !t.fraction_of_critical) t.fraction_of_critical = default_fraction;
  return t;
}

SleepConfig read_sleep(const Value& v) {
  MapReader m(v);
  SleepConfig c;
  c.enabled = m.boolean_or("enabled", true);  // writing the section means "sleep"
  c.speed = m.number_or("speed", c.speed, Range::greater(0));
  c.rest_time = m.number_or("rest_time", c.rest_time, Range::greater(0));
  c.tool_clearance = m.number_or("tool_clearance", c.tool_clearance, Range::greater(0));
  if (const auto w = m.find("wake_speed")) c.wake_speed = w->number(Range::at_least(c.speed));
  else c.wake_speed = 4.0 * c.speed;
  c.balance_interval = static_cast<long>(m.integer_or("balance_interval", c.balance_interval, Range::closed(0, 1e9)));
  c.unbalance = m.number_or("unbalance", c.unbalance, Range::greater(0));
  m.finish();
  return c;
}

SimulationConfig read_simulation(const Value& v) {
  MapReader m(v);
  SimulationConfig s;
  s.gravity = m.vec3_or("gravity", s.gravity);
  if (const auto p = m.find("preset"))
    s.preset = p->choice<Preset>({{"none", Preset::none},
                                  {"accurate", Preset::accurate},
                                  {"balanced", Preset::balanced},
                                  {"interactive", Preset::interactive}});
  // The preset fills what the scene leaves open; an explicit key wins.
  const PresetKnobs& knobs = preset_knobs(s.preset);
  if (const auto ts = m.find("time_step")) {
    s.time_step = read_time_step(*ts, knobs.fraction_of_critical);
  } else {
    s.time_step.fraction_of_critical = knobs.fraction_of_critical;
  }
  if (s.preset != Preset::none) s.time_step.chosen = true;
  s.softening = m.number_or("softening", knobs.softening, Range::closed(1, 1e4));
  if (m.find("coarse_graining") || m.find("grain_budget")) {
    const std::string size = m.one_of({"coarse_graining", "grain_budget"});
    if (size == "coarse_graining") s.coarse_graining = m.find("coarse_graining")->number(Range::closed(1, 5));
    else s.grain_budget = static_cast<long>(m.find("grain_budget")->integer(Range::at_least(1)));
  } else {
    s.coarse_graining = knobs.coarse_graining;
    s.grain_budget = knobs.grain_budget;
    s.grain_budget_from_preset = knobs.grain_budget > 0;
  }
  s.duration = m.number("duration", Range::greater(0));
  s.seed = static_cast<unsigned long>(m.integer_or("seed", static_cast<long long>(s.seed), Range::at_least(0)));
  s.skin = m.number_or("skin", s.skin, Range::at_least(0));
  s.skin_fraction = m.number_or("skin_fraction", knobs.skin_fraction, Range::open_closed(0, 2));
  s.global_damping = m.number_or("global_damping", s.global_damping, Range::closed_open(0, 1));
  s.threads = static_cast<int>(m.integer_or("threads", s.threads, Range::closed(0, 1e6)));
  s.blowup_factor = m.number_or("blowup_factor", s.blowup_factor, Range::greater(1));
  s.energy_growth_factor = m.number_or("energy_growth_factor", s.energy_growth_factor, Range::greater(1));
  s.overlap_limit = m.number_or("overlap_limit", s.overlap_limit, Range::greater(0));
  s.plane_strain = m.boolean_or("plane_strain", s.plane_strain);
  if (const auto sl = m.find("sleep")) {
    s.sleep = read_sleep(*sl);
  } else if (knobs.sleep) {
    s.sleep.enabled = true;  // with read_sleep's defaults; check_sleep drops it where the scene cannot sleep
    s.sleep.wake_speed = 4.0 * s.sleep.speed;
    s.sleep_from_preset = true;
  }
  m.finish();
  return s;
}

DepositionConfig read_deposition(const Value& v) {
  MapReader m(v);
  DepositionConfig d;
  d.enabled = m.boolean_or("enabled", true);  // writing the section means "deposit"
  d.kinetic_energy_per_particle =
      m.number_or("kinetic_energy_per_particle", d.kinetic_energy_per_particle, Range::greater(0));
  d.max_time = m.number_or("max_time", d.max_time, Range::greater(0));
  d.check_interval = m.number_or("check_interval", d.check_interval, Range::greater(0));
  if (const auto f = m.find("friction")) d.friction = f->number(Range::closed(0, 10));
  m.finish();
  return d;
}

PreparationConfig read_preparation(const Value& v, std::optional<Value>& target_value) {
  MapReader m(v);
  PreparationConfig p;
  p.enabled = true;
  if (m.one_of({"radius_expansion", "undercompaction"}) == "undercompaction") {
    MapReader r(*m.find("undercompaction"));
    m.finish();
    UndercompactionConfig c;
    target_value = r.get("target_porosity");
    c.target_porosity = target_value->number(Range{0.0, 1.0, true, true});
    c.layers = static_cast<long>(r.get("layers").integer(Range::closed(1, 1e6)));
    c.piston_speed = r.number_or("piston_speed", c.piston_speed, Range::greater(0));
    c.decompression_speed = r.number_or("decompression_speed", c.decompression_speed, Range::greater(0));
    if (const auto w = r.find("piston")) c.piston = w->name();
    c.tolerance = r.number_or("tolerance", c.tolerance, Range::open_closed(0, 0.05));
    r.finish();
    p.undercompaction = c;
    return p;
  }
  const Value re = m.get("radius_expansion");
  m.finish();
  MapReader r(re);
  RadiusExpansionConfig& c = p.radius_expansion;
  target_value = r.get("target_porosity");
  c.target_porosity = target_value->number(Range{0.0, 1.0, true, true});
  if (const auto reg = r.find("region")) c.region = read_box_region(*reg);
  c.friction = r.number_or("friction", c.friction, Range::closed(0, 10));
  c.tolerance = r.number_or("tolerance", c.tolerance, Range::open_closed(0, 0.05));
  c.growth_per_stage = r.number_or("growth_per_stage", c.growth_per_stage, Range::open_closed(0, 0.1));
  c.stage_steps = static_cast<long>(r.integer_or("stage_steps", c.stage_steps, Range::at_least(1)));
  c.max_time = r.number_or("max_time", c.max_time, Range::greater(0));
  r.finish();
  return p;
}

const std::vector<std::pair<std::string, SeriesQuantity>> kQuantities = {
    {"time", SeriesQuantity::time},
    {"step", SeriesQuantity::step},
    {"kinetic_energy", SeriesQuantity::kinetic_energy},
    {"translational_kinetic_energy", SeriesQuantity::translational_kinetic_energy},
    {"rotational_kinetic_energy", SeriesQuantity::rotational_kinetic_energy},
    {"gravitational_energy", SeriesQuantity::gravitational_energy},
    {"elastic_energy", SeriesQuantity::elastic_energy},
    {"damping_dissipation", SeriesQuantity::damping_dissipation},
    {"friction_dissipation", SeriesQuantity::friction_dissipation},
    {"total_energy", SeriesQuantity::total_energy},
    {"energy_balance", SeriesQuantity::energy_balance},
    {"contact_count", SeriesQuantity::contact_count},
    {"wall_contact_count", SeriesQuantity::wall_contact_count},
    {"coordination_number", SeriesQuantity::coordination_number},
    {"wall_forces", SeriesQuantity::wall_forces},
    {"max_overlap_ratio", SeriesQuantity::max_overlap_ratio},
    {"particle_count", SeriesQuantity::particle_count},
    {"tool_forces", SeriesQuantity::tool_forces},
    {"tool_torques", SeriesQuantity::tool_torques},
    {"tool_forces_body", SeriesQuantity::tool_forces_body},
    {"tool_work", SeriesQuantity::tool_work},
    {"tool_fill", SeriesQuantity::tool_fill},
    {"tool_torques_body", SeriesQuantity::tool_torques_body},
    {"tool_wrench_mean", SeriesQuantity::tool_wrench_mean},
    {"tool_pose", SeriesQuantity::tool_pose},
    {"tool_energy_per_volume", SeriesQuantity::tool_energy_per_volume},
    {"broken_bonds", SeriesQuantity::broken_bonds}};

std::string read_file_name(MapReader& m, const std::string& fallback) {
  const auto v = m.find("file");
  if (!v) return fallback;
  const std::string s = v->string();
  if (s.empty()) v->fail("file name must not be empty");
  return s;
}

TimeSeriesOutput read_timeseries(const Value& v) {
  MapReader m(v);
  TimeSeriesOutput o;
  o.file = read_file_name(m, o.file);
  o.interval = m.number("interval", Range::greater(0));
  for (const Value& item : m.get("quantities").non_empty_list()) {
    const SeriesQuantity q = item.choice(kQuantities);
    if (std::find(o.quantities.begin(), o.quantities.end(), q) != o.quantities.end()) {
      item.fail("quantity '" + item.string() + "' is listed twice");
    }
    o.quantities.push_back(q);
  }
  m.finish();
  return o;
}

TraceOutput read_traces(const Value& v) {
  MapReader m(v);
  TraceOutput o;
  o.file = read_file_name(m, o.file);
  o.interval = m.number("interval", Range::greater(0));
  for (const Value& item : m.get("ids").non_empty_list()) {
    const long id = static_cast<long>(item.integer(Range::at_least(0)));
    if (std::find(o.ids.begin(), o.ids.end(), id) != o.ids.end()) {
      item.fail("id " + std::to_string(id) + " is listed twice");
    }
    o.ids.push_back(id);
  }
  m.finish();
  return o;
}

FrameOutput read_frames(const Value& v) {
  MapReader m(v);
  FrameOutput o;
  o.file = read_file_name(m, o.file);
  o.interval = m.number("interval", Range::greater(0));
  o.contacts = m.boolean_or("contacts", o.contacts);
  o.compression = static_cast<int>(m.integer_or("compression", o.compression, Range::closed(0, 9)));
  m.finish();
  return o;
}

CheckpointOutput read_checkpoint(const Value& v) {
  MapReader m(v);
  CheckpointOutput o;
  o.file = read_file_name(m, o.file);
  o.interval = m.number("interval", Range::greater(0));
  m.finish();
  return o;
}

OutputConfig read_outputs(const Value& v) {
  MapReader m(v);
  OutputConfig o;
  if (const auto x = m.find("timeseries")) o.timeseries = read_timeseries(*x);
  if (const auto x = m.find("traces")) o.traces = read_traces(*x);
  if (const auto x = m.find("frames")) o.frames = read_frames(*x);
  if (const auto x = m.find("checkpoint")) o.checkpoint = read_checkpoint(*x);
  m.finish();
  return o;
}

// ---------------------------------------------------------------------------------------------
// 5. Whole-scene checks
// ---------------------------------------------------------------------------------------------

void check_pairs_covered(const SceneConfig& scene, const ParseState& state) {
  std::map<std::pair<std::string, std::string>, bool> defined;
  for (const auto& i : scene.interactions) defined[sorted_pair(i.material_a, i.material_b)] = true;
  const auto require = [&](const std::string& a, const std::string& b, const std::string& why) {
    if (defined.count(sorted_pair(a, b)) == 0) {
      throw_error(scene.source, "interactions",
                  "missing interaction for material pair (" + a + ", " + b + ") (" + why + ")");
    }
  };
  const auto& p = state.particle_materials;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i; j < p.size(); ++j) require(p[i], p[j], "particles meet particles");
  }
  for (const auto& a : p) {
    for (const auto& w : state.wall_materials) require(a, w, "particles meet walls");
    for (const auto& t : state.tool_materials) require(a, t, "particles meet tools");
  }
}

void check_spheres_in_domain(const SceneConfig& scene, const ParseState& state) {
  const DomainConfig& d = scene.domain;
  for (const SphereRef& s : state.explicit_spheres) {
    const Vec3Config& p = s.position;
    const double r = s.radius;
    const bool inside = p.x - r >= d.min.x && p.x + r <= d.max.x && p.y - r >= d.min.y &&
                        p.y + r <= d.max.y && p.z - r >= d.min.z && p.z + r <= d.max.z;
    if (!inside) {
      throw_error(scene.source, s.path,
                  "sphere at " + format_vec3(p) + " with radius " + format_number(r) +
                      " is not inside the domain [" + format_vec3(d.min) + ", " + format_vec3(d.max) + "]");
    }
  }
}

// Cell grid with cells of at least the largest diameter: overlapping spheres are then in the
// same or adjacent cells. Spheres are inside the domain here, so cell indices are bounded.
void check_spheres_disjoint(const SceneConfig& scene, const ParseState& state) {
  const auto& spheres = state.explicit_spheres;
  if (spheres.size() < 2) return;
  double max_r = 0;
  for (const auto& s : spheres) max_r = std::max(max_r, s.radius);
  const DomainConfig& d = scene.domain;
  const double extent = std::max({d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z});
  const double cell = std::max(2 * max_r, extent / 1e6);

  struct CellHash {
    std::size_t operator()(const std::array<long long, 3>& c) const {
      return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<long long, 3>, std::vector<std::size_t>, CellHash> grid;
  const auto cell_of = [&](const Vec3Config& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor((p.x - d.min.x) / cell)),
                                    static_cast<long long>(std::floor((p.y - d.min.y) / cell)),
                                    static_cast<long long>(std::floor((p.z - d.min.z) / cell))};
  };
  constexpr double kRelativeTolerance = 1e-6;
  for (std::size_t j = 0; j < spheres.size(); ++j) {
    const auto c = cell_of(spheres[j].position);
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto found = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (found == grid.end()) continue;
          for (const std::size_t i : found->second) {
            const Vec3Config& a = spheres[i].position;
            const Vec3Config& b = spheres[j].position;
            const double dist = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                          (a.z - b.z) * (a.z - b.z));
            const double contact = spheres[i].radius + spheres[j].radius;
            if (dist < contact * (1 - kRelativeTolerance)) {
              throw_error(scene.source, spheres[j].path,
                          "overlaps " + spheres[i].path + " (centre distance " + format_number(dist) +
                              " < sum of radii " + format_number(contact) + ")");
            }
          }
        }
      }
    }
    grid[c].push_back(j);
  }
}

// Plane strain keeps every centre on y = 0 and every velocity in plane: the domain must hold that
// plane, generation regions must be boxes across it, and explicit spheres must lie in it.
void check_plane_strain(const SceneConfig& scene) {
  if (!scene.simulation.plane_strain) return;
  const auto& d = scene.domain;
  if (!(d.min.y < 0 && d.max.y > 0)) {
    throw_error(scene.source, "domain",
                "plane strain (simulation.plane_strain: true) needs a domain with min y < 0 < max y; got y in [" +
                    format_number(d.min.y) + ", " + format_number(d.max.y) + "]");
  }
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const std::string at = "particles." + std::to_string(k);
    if (const auto* ex = std::get_if<ExplicitParticles>(&scene.particles[k])) {
      for (std::size_t q = 0; q < ex->spheres.size(); ++q) {
        const ExplicitSphere& sp = ex->spheres[q];
        const std::string sat = at + ".explicit.spheres." + std::to_string(q);
        if (sp.position.y != 0)
          throw_error(scene.source, sat + ".position",
                      "plane strain: y must be 0, got " + format_number(sp.position.y));
        if (sp.velocity.y != 0)
          throw_error(scene.source, sat + ".velocity",
                      "plane strain: the y component must be 0, got " + format_number(sp.velocity.y));
        if (sp.angular_velocity.x != 0 || sp.angular_velocity.z != 0)
          throw_error(scene.source, sat + ".angular_velocity",
                      "plane strain: only the y component may be non-zero, got " +
                          format_vec3(sp.angular_velocity));
      }
    } else if (const auto* lat = std::get_if<LatticeParticles>(&scene.particles[k])) {
      if (!(lat->region.min.y <= 0 && lat->region.max.y >= 0))
        throw_error(scene.source, at + ".lattice.region",
                    "plane strain: the region must contain the plane y = 0");
    } else if (const auto* cl = std::get_if<ClumpParticles>(&scene.particles[k])) {
      if (!template_plane_normal(clump_source_spheres(*cl)))
        throw_error(scene.source, at + ".clumps.template",
                    "plane strain takes planar clumps only (every sphere centre in one plane, e.g. the "
                    "built-in 'flat'); " + (cl->template_name.empty() ? std::string("the given spheres are")
                                                                      : "'" + cl->template_name + "' is") +
                        " not planar");
      if (!(cl->region.min.y <= 0 && cl->region.max.y >= 0))
        throw_error(scene.source, at + ".clumps.region", "plane strain: the region must contain the plane y = 0");
    } else if (const auto* rnd = std::get_if<RandomParticles>(&scene.particles[k])) {
      const auto* box = std::get_if<BoxRegion>(&rnd->region);
      if (!box)
        throw_error(scene.source, at + ".random.region",
                    "plane strain: the region must be a box (disks are placed on y = 0)");
      if (!(box->min.y <= 0 && box->max.y >= 0))
        throw_error(scene.source, at + ".random.region.box",
                    "plane strain: the box must contain the plane y = 0, got y in [" +
                        format_number(box->min.y) + ", " + format_number(box->max.y) + "]");
    }
  }
}

// The target must lie where a random packing of the grading can be: above random close packing
// and below random loose packing (generate/sample_preparation.h states the bounds and sources).
void check_target_porosity(const SceneConfig& scene, const Value& v) {
  const bool layers = scene.preparation.undercompaction.has_value();
  const std::string method = layers ? "undercompaction" : "radius expansion";
  if (!scene.bed_file.empty()) v.fail(method + " needs generated particles, not a bed (particles.from_file)");
  const double target = layers ? scene.preparation.undercompaction->target_porosity
                               : scene.preparation.radius_expansion.target_porosity;
  for (const auto& source : scene.particles) {
    if (!std::holds_alternative<ClumpParticles>(source)) continue;
    if (layers) v.fail(method + " takes spheres; the scene has clumps");
    // Packing bounds of clumps depend on their shape; these bracket random packings of rounded
    // non-spherical grains (3-D: ellipsoids jam up to phi = 0.735, Donev et al., Science
    // 303:990, 2004; 2-D: a little beyond the disks' 0.14-0.25); a target the clumps cannot hold
    // is reported by the run itself (tolerance).
    const bool plane = scene.simulation.plane_strain;
    const double lo = plane ? 0.10 : 0.25, hi = plane ? 0.30 : 0.55;
    if (target < lo)
      v.fail("value " + format_number(target) + " cannot be reached: it is below " + format_number(lo) +
             ", denser than random packings of rounded non-spherical grains" +
             (plane ? std::string(" in 2-D") : std::string(" (phi up to about 0.74)")));
    if (target > hi)
      v.fail("value " + format_number(target) + " cannot be reached: it is above " + format_number(hi) +
             ", looser than random packings of frictional grains hold under gravity");
    return;
  }
  const auto bounds = reachable_porosity(grading_stats(scene_diameters(scene)), scene.simulation.plane_strain);
  if (target < bounds.min)
    v.fail("value " + format_number(target) + " cannot be reached: it is " + bounds.reason_min);
  if (target > bounds.max)
    v.fail("value " + format_number(target) + " cannot be reached: it is " + bounds.reason_max);
}

// `particles: {from_file: bed.h5}`: a saved bed replaces the particle sources. The file is opened
// here so that a missing or foreign file, or a material the scene lacks, is named by its key.
void read_bed_source(const Value& v, ParseState& state, SceneConfig& scene) {
  MapReader m(v);
  const Value file = m.get("from_file");
  m.finish();
  scene.bed_file = read_existing_file(file, state);
  std::vector<std::string> names;
  try {
    names = io::bed_material_names(scene.bed_file);
  } catch (const Error& e) {
    file.fail(std::string("cannot use bed: ") + e.what());
  }
  for (const auto& name : names) {
    if (std::find(state.materials.begin(), state.materials.end(), name) == state.materials.end())
      file.fail("bed material '" + name + "' is not defined in materials (defined: " +
                join_quoted(state.materials) + ")");
    add_unique(state.particle_materials, name);
  }
}

// ---- labtest (docs/lab-tests.md) ------------------------------------------------------------

// The keys every lab test shares: the dynamic-loading check and the stress-controlled walls.
void read_labtest_common(MapReader& m, labtest::LabtestConfig& c);

// Confined compression (docs/lab-tests.md): the walls of the cell, the plate's speed and force,
// the fit's windows.
void read_oedometer(MapReader& m, labtest::LabtestConfig& c) {
  labtest::OedometerConfig& o = c.oedometer;
  o.cylinder = m.get("cylinder").name();
  o.bottom = m.get("bottom").name();
  o.top = m.get("top").name();
  o.plate_speed = m.number("plate_speed", Range::greater(0));
  o.target_force = m.number("target_force", Range::greater(0));
  o.seating_force_fraction =
      m.number_or("seating_force_fraction", o.seating_force_fraction, Range::open_closed(0, 0.5));
  o.unload_force_fraction =
      m.number_or("unload_force_fraction", o.unload_force_fraction, Range::open_closed(0, 0.5));
  o.record_strain_interval =
      m.number_or("record_strain_interval", o.record_strain_interval, Range::open_closed(0, 0.01));
  if (const auto t = m.find("tangent_stress_fractions")) {
    o.tangent_stress_fractions.clear();
    for (const Value& item : t->non_empty_list()) {
      const double f = item.number(Range{0.0, 1.0, true, true});
      if (!o.tangent_stress_fractions.empty() && f <= o.tangent_stress_fractions.back())
        item.fail("value " + format_number(f) + " must be above the previous fraction (strictly increasing)");
      o.tangent_stress_fractions.push_back(f);
    }
  }
  o.modulus_window = m.number_or("modulus_window", o.modulus_window, Range::open_closed(0, 0.5));
  o.unload_window = m.number_or("unload_window", o.unload_window, Range::open_closed(0, 1));
  o.k0_stress_fraction = m.number_or("k0_stress_fraction", o.k0_stress_fraction, Range::closed_open(0, 1));
  read_labtest_common(m, c);
}

// The shallow strip footing (docs/lab-tests.md): the bin, the footing's material, width, speed
// and settlement, the ultimate-load criterion and what q_u is compared with. It shares only the
// dynamic-loading check with the other tests (it has no servo and no consolidation).
void read_footing(MapReader& m, ParseState& state, labtest::LabtestConfig& c) {
  labtest::FootingConfig& f = c.footing;
  f.bin = m.get("bin").name();
  f.material = read_material_ref(m.get("material"), state);
  add_unique(state.tool_materials, f.material);
  f.width = m.number("width", Range::greater(0));
  f.speed = m.number("speed", Range::greater(0));
  f.max_settlement = m.number_or("max_settlement", f.max_settlement, Range::open_closed(0, 1));
  f.record_interval = m.number_or("record_interval", f.record_interval, Range::open_closed(0, 0.05));
  if (f.record_interval > f.max_settlement / 10) {
    const auto given = m.find("record_interval");
    (given ? *given : m.get("max_settlement"))
        .fail("record_interval " + format_number(f.record_interval) + " gives fewer than 10 rows up to max_settlement " +
              format_number(f.max_settlement) + " (allowed: record_interval at most max_settlement / 10)");
  }
  f.ultimate_settlement =
      m.number_or("ultimate_settlement", f.ultimate_settlement, Range::open_closed(0, f.max_settlement));
  f.peak_drop = m.number_or("peak_drop", f.peak_drop, Range{0.0, 0.5, true, true});
  if (const auto p = m.find("peak"))
    f.peak = p->choice<labtest::PeakRule>({{"first", labtest::PeakRule::first}, {"largest", labtest::PeakRule::largest}});
  const auto phi = m.find("friction_angle");
  const auto from = m.find("friction_angle_from");
  if (phi && from) from->fail("give friction_angle or friction_angle_from, not both");
  if (phi) f.friction_angle = phi->number(Range{0.0, 60.0, true, true}) * M_PI / 180;
  if (from) f.friction_angle_from = read_existing_file(*from, state);
  if (const auto n = m.find("n_gamma"))
    f.n_gamma = n->choice<labtest::NGammaFormula>({{"meyerhof", labtest::NGammaFormula::meyerhof},
                                                   {"hansen", labtest::NGammaFormula::hansen},
                                                   {"vesic", labtest::NGammaFormula::vesic}});
  f.grid_cell = m.number_or("grid_cell", f.grid_cell, Range::at_least(0));
  if (const auto s = m.find("strike_off")) f.strike_off = s->number(Range::closed(0, 20));
  c.inertial_number_limit =
      m.number_or("inertial_number_limit", c.inertial_number_limit, Range{0.0, 1.0, true, true});
  c.refuse_dynamic = m.boolean_or("refuse_dynamic", c.refuse_dynamic);
}

// Direct shear (docs/lab-tests.md): the cap, the split box, the normal stresses, the lower
// half's speed and travel.
void read_direct_shear(MapReader& m, labtest::LabtestConfig& c) {
  labtest::DirectShearConfig& d = c.direct_shear;
  d.top = m.get("top").name();
  {
    MapReader b(m.get("box"));
    d.box.length = b.number("length", Range::greater(0));
    d.box.width = b.number("width", Range::greater(0));
    d.box.lower_height = b.number("lower_height", Range::greater(0));
    d.box.upper_height = b.number("upper_height", Range::greater(0));
    b.finish();
  }
  d.gap = m.number_or("gap", d.gap, Range::at_least(0));
  for (const Value& item : m.get("normal_stresses").non_empty_list()) {
    const double s = item.number(Range::greater(0));
    if (!d.normal_stresses.empty() && s <= d.normal_stresses.back())
      item.fail("value " + format_number(s) + " must be above the previous stress (strictly increasing)");
    d.normal_stresses.push_back(s);
  }
  d.shear_speed = m.number("shear_speed", Range::greater(0));
  d.max_displacement = m.number_or("max_displacement", 0.1 * d.box.length, Range::open_closed(0, 0.5 * d.box.length));
  d.record_interval =
      m.number_or("record_interval", d.max_displacement / 100, Range::open_closed(0, d.max_displacement / 10));
  d.shear_band_thickness = m.number_or("shear_band_thickness", d.shear_band_thickness, Range::at_least(1));
  c.residual_fraction = m.number_or("residual_fraction", c.residual_fraction, Range::open_closed(0, 0.5));
  read_labtest_common(m, c);
}

// Dynamic torsional shear (docs/lab-tests.md): the cell's walls, the vertical stress, the
// harmonic rotation's amplitudes, frequency and sampling.
void read_torsional(MapReader& m, labtest::LabtestConfig& c) {
  labtest::TorsionalConfig& t = c.torsional;
  t.cylinder = m.get("cylinder").name();
  t.bottom = m.get("bottom").name();
  t.top = m.get("top").name();
  t.vertical_stress = m.number("vertical_stress", Range::greater(0));
  for (const Value& item : m.get("shear_strain_amplitudes").non_empty_list()) {
    const double g = item.number(Range::open_closed(0, 0.05));
    if (!t.shear_strain_amplitudes.empty() && g <= t.shear_strain_amplitudes.back())
      item.fail("value " + format_number(g) + " must be above the previous amplitude (strictly increasing)");
    t.shear_strain_amplitudes.push_back(g);
  }
  t.frequency = m.number("frequency", Range::greater(0));
  t.cycles = static_cast<int>(m.integer_or("cycles", t.cycles, Range::closed(2, 1000)));
  t.analysed_cycles = static_cast<int>(m.integer_or("analysed_cycles", t.analysed_cycles, Range::closed(1, 999)));
  if (t.analysed_cycles >= t.cycles)
    m.get("analysed_cycles").fail("value " + std::to_string(t.analysed_cycles) + " must be below cycles " +
                                  std::to_string(t.cycles) + " (the first cycle starts from rest and is not analysed)");
  t.records_per_cycle =
      static_cast<int>(m.integer_or("records_per_cycle", t.records_per_cycle, Range::closed(16, 10000)));
  t.radius_fraction = m.number_or("radius_fraction", t.radius_fraction, Range::open_closed(0, 1));
  t.frequency_ratio_limit = m.number_or("frequency_ratio_limit", t.frequency_ratio_limit, Range{0.0, 1.0, true, true});
  t.min_particles_across = m.number_or("min_particles_across", t.min_particles_across, Range::at_least(1));
  read_labtest_common(m, c);
}

// The element tests' cell: a box wall's name, or a map naming its shape and walls.
void read_element_cell(const Value& v, labtest::LabtestConfig& c) {
  if (!v.node().IsMap()) {
    c.cell = v.name();
    return;
  }
  MapReader m(v);
  c.cell_shape = m.get("shape").choice<labtest::CellShape>(
      {{"box", labtest::CellShape::box}, {"cylinder", labtest::CellShape::cylinder}});
  if (c.cell_shape == labtest::CellShape::box) {
    c.cell = m.get("wall").name();
  } else {
    labtest::CylinderCellConfig& y = c.cylinder_cell;
    y.cylinder = m.get("cylinder").name();
    y.bottom = m.get("bottom").name();
    y.top = m.get("top").name();
    y.min_particles_across = m.number_or("min_particles_across", y.min_particles_across, Range::at_least(1));
  }
  m.finish();
}

// The angle of repose (docs/lab-tests.md): the floor, the tube (material, axis, size), its lift,
// when the heap counts as settled, how its surface is fitted, and the seeds. It shares only the
// dynamic-loading check with the other tests, with a default limit of its own.
void read_repose(MapReader& m, ParseState& state, labtest::LabtestConfig& c) {
  labtest::ReposeConfig& r = c.repose;
  r.floor = m.get("floor").name();
  r.material = read_material_ref(m.get("material"), state);
  add_unique(state.tool_materials, r.material);
  if (const auto centre = m.find("centre")) {
    const std::vector<double> xy = read_numbers(*centre, 2, "numbers (x, y of the axis, m)");
    r.centre_x = xy[0];
    r.centre_y = xy[1];
  }
  r.radius = m.number("radius", Range::greater(0));
  r.height = m.number("height", Range::greater(0));
  r.facets = static_cast<int>(m.integer_or("facets", r.facets, Range::closed(12, 360)));
  r.lift_speed = m.number("lift_speed", Range::greater(0));
  r.lift_clearance = m.number_or("lift_clearance", r.lift_clearance, Range::open_closed(0, 100));
  r.min_particles_across = m.number_or("min_particles_across", r.min_particles_across, Range::at_least(1));
  r.kinetic_ratio = m.number_or("kinetic_ratio", r.kinetic_ratio, Range{0.0, 1.0, true, true});
  r.settle_max_time = m.number_or("settle_max_time", r.settle_max_time, Range::greater(0));
  r.check_interval = m.number_or("check_interval", r.check_interval, Range::greater(0));
  r.sectors = static_cast<int>(m.integer_or("sectors", r.sectors, Range::closed(1, 72)));
  r.bin_width = m.number_or("bin_width", r.bin_width, Range::at_least(0));
  r.toe_height = m.number_or("toe_height", r.toe_height, Range::closed(0.5, 20));
  r.fit_from = m.number_or("fit_from", r.fit_from, Range::closed_open(0, 1));
  r.fit_to = m.number_or("fit_to", r.fit_to, Range::open_closed(r.fit_from, 1));
  if (const auto seeds = m.find("seeds")) {
    for (const Value& item : seeds->non_empty_list()) {
      const auto seed = static_cast<unsigned long>(item.integer(Range::at_least(0)));
      if (std::find(r.seeds.begin(), r.seeds.end(), seed) != r.seeds.end())
        item.fail("seed " + std::to_string(seed) + " is listed twice (each seed gives one heap)");
      r.seeds.push_back(seed);
    }
  }
  // A heap forms from a column that collapses over a fraction of a second: a lift much slower
  // than that is quasi-static at a far higher inertial number than a slow shear test's.
  c.inertial_number_limit = m.number_or("inertial_number_limit", 0.05, Range{0.0, 1.0, true, true});
  c.refuse_dynamic = m.boolean_or("refuse_dynamic", c.refuse_dynamic);
}

std::shared_ptr<const labtest::LabtestConfig> read_labtest(const Value& v, ParseState& state) {
  MapReader m(v);
  auto c = std::make_shared<labtest::LabtestConfig>();
  c->kind = m.get("kind").choice<labtest::LabtestKind>({{"triaxial", labtest::LabtestKind::triaxial},
                                                         {"biaxial", labtest::LabtestKind::biaxial},
                                                         {"oedometer", labtest::LabtestKind::oedometer},
                                                         {"footing", labtest::LabtestKind::footing},
                                                         {"direct_shear", labtest::LabtestKind::direct_shear},
                                                         {"torsional_shear", labtest::LabtestKind::torsional_shear},
                                                         {"repose", labtest::LabtestKind::repose}});
  if (c->kind == labtest::LabtestKind::repose) {
    read_repose(m, state, *c);
    m.finish();
    return c;
  }
  if (c->kind == labtest::LabtestKind::torsional_shear) {
    read_torsional(m, *c);
    m.finish();
    return c;
  }
  if (c->kind == labtest::LabtestKind::direct_shear) {
    read_direct_shear(m, *c);
    m.finish();
    return c;
  }
  if (c->kind == labtest::LabtestKind::footing) {
    read_footing(m, state, *c);
    m.finish();
    return c;
  }
  if (c->kind == labtest::LabtestKind::oedometer) {
    read_oedometer(m, *c);
    m.finish();
    return c;
  }
  read_element_cell(m.get("cell"), *c);
  const Value pressures = m.get("confining_pressures");
  for (const Value& item : pressures.non_empty_list()) {
    const double p = item.number(Range::greater(0));
    if (!c->confining_pressures.empty() && p <= c->confining_pressures.back())
      item.fail("value " + format_number(p) + " must be above the previous pressure (strictly increasing)");
    c->confining_pressures.push_back(p);
  }
  c->axial_strain_rate = m.number("axial_strain_rate", Range::greater(0));
  c->max_axial_strain = m.number_or("max_axial_strain", c->max_axial_strain, Range::open_closed(0, 0.5));
  c->record_strain_interval =
      m.number_or("record_strain_interval", c->record_strain_interval, Range::open_closed(0, 0.1));
  if (c->record_strain_interval > c->max_axial_strain / 10) {
    if (const auto given = m.find("record_strain_interval"))
      given->fail("value " + format_number(c->record_strain_interval) + " gives fewer than 10 rows up to max_axial_strain " +
                  format_number(c->max_axial_strain) + " (allowed: at most max_axial_strain / 10)");
    m.get("max_axial_strain")
        .fail("value " + format_number(c->max_axial_strain) + " gives fewer than 10 rows of record_strain_interval " +
              format_number(c->record_strain_interval) + " (allowed: at least 10 record_strain_interval)");
  }
  c->residual_fraction = m.number_or("residual_fraction", c->residual_fraction, Range::open_closed(0, 0.5));
  c->dilatancy_window = m.number_or("dilatancy_window", c->dilatancy_window, Range::open_closed(0, 0.2));
  read_labtest_common(m, *c);
  m.finish();
  return c;
}

void read_labtest_common(MapReader& m, labtest::LabtestConfig& lc) {
  labtest::LabtestConfig* c = &lc;
  c->inertial_number_limit =
      m.number_or("inertial_number_limit", c->inertial_number_limit, Range{0.0, 1.0, true, true});
  c->refuse_dynamic = m.boolean_or("refuse_dynamic", c->refuse_dynamic);
  if (const auto s = m.find("servo")) {
    MapReader r(*s);
    c->servo.fraction = r.number_or("fraction", c->servo.fraction, Range::open_closed(0, 0.5));
    if (const auto ms = r.find("max_speed")) c->servo.max_speed = ms->number(Range::greater(0));
    r.finish();
  }
  if (const auto s = m.find("consolidation")) {
    MapReader r(*s);
    auto& k = c->consolidation;
    k.tolerance = r.number_or("tolerance", k.tolerance, Range::open_closed(0, 0.2));
    k.kinetic_ratio = r.number_or("kinetic_ratio", k.kinetic_ratio, Range{0.0, 1.0, true, true});
    k.max_time = r.number_or("max_time", k.max_time, Range::greater(0));
    k.check_interval = r.number_or("check_interval", k.check_interval, Range::greater(0));
    if (const auto f = r.find("friction")) k.friction = f->number(Range::closed(0, 10));
    if (const auto d = r.find("global_damping")) k.global_damping = d->number(Range::closed_open(0, 1));
    r.finish();
  }
}

Vec3 to_vec3(const Vec3Config& v) { return Vec3(v.x, v.y, v.z); }

const WallConfig* find_wall(const SceneConfig& scene, const std::string& name) {
  for (const WallConfig& w : scene.walls)
    if (w.name == name) return &w;
  return nullptr;
}

// The oedometer's cell: a cylinder closed by two planes normal to its axis, facing each other,
// none with a motion of its own (the test drives the top plate).
// The torsional shear test's cell is the same: a cylinder and two plates.
struct CylinderCellNames {
  std::string cylinder, bottom, top;
};

// `prefix`: where the keys naming the walls live ("labtest." or "labtest.cell.").
void check_cylinder_cell(const SceneConfig& scene, const CylinderCellNames& o, const std::string& prefix) {
  const labtest::LabtestConfig& lt = *scene.labtest;
  std::vector<std::string> names;
  for (const WallConfig& w : scene.walls) names.push_back(w.name);
  auto get = [&](const std::string& key, const std::string& name) -> const WallConfig& {
    const WallConfig* w = find_wall(scene, name);
    if (!w)
      throw_error(scene.source, prefix + key, "unknown wall '" + name + "' (defined: " + join_quoted(names) + ")");
    if (!std::holds_alternative<FixedMotion>(w->motion) ||
        Vec3(w->angular_velocity.x, w->angular_velocity.y, w->angular_velocity.z).squaredNorm() > 0)
      throw_error(scene.source, prefix + key, "wall '" + name + "' must have no motion: the lab test drives the plate");
    return *w;
  };
  const WallConfig& cyl = get("cylinder", o.cylinder);
  const auto* c = std::get_if<CylinderWall>(&cyl.geometry);
  if (!c) throw_error(scene.source, prefix + "cylinder", "wall '" + o.cylinder + "' must be a cylinder");
  if (scene.simulation.plane_strain)
    throw_error(scene.source, "labtest.kind", std::string(labtest::kind_name(lt.kind)) +
                                                  " needs a 3-D sample (simulation.plane_strain is true)");
  const Vec3 axis = to_vec3(c->axis_direction);
  for (const char* key : {"bottom", "top"}) {
    const std::string& name = std::string(key) == "bottom" ? o.bottom : o.top;
    const auto* p = std::get_if<PlaneWall>(&get(key, name).geometry);
    if (!p) throw_error(scene.source, prefix + key, "wall '" + name + "' must be a plane");
    if (std::abs(std::abs(to_vec3(p->normal).dot(axis)) - 1) > 1e-9)
      throw_error(scene.source, prefix + key,
                  "plane '" + name + "' must be normal to the axis of cylinder '" + o.cylinder + "'");
  }
  const PlaneWall& top = std::get<PlaneWall>(find_wall(scene, o.top)->geometry);
  const PlaneWall& bottom = std::get<PlaneWall>(find_wall(scene, o.bottom)->geometry);
  const Vec3 n_bottom = to_vec3(bottom.normal);
  if (n_bottom.dot(to_vec3(top.normal)) > 0 ||
      (to_vec3(top.point) - to_vec3(bottom.point)).dot(n_bottom) <= 0)
    throw_error(scene.source, prefix + "top",
                "plane '" + o.top + "' must face plane '" + o.bottom + "' across the sample (normals opposite, "
                "each pointing into the sample)");
}

void check_oedometer_walls(const SceneConfig& scene) {
  const labtest::LabtestConfig& lt = *scene.labtest;
  const bool torsional = lt.kind == labtest::LabtestKind::torsional_shear;
  check_cylinder_cell(scene,
                      torsional ? CylinderCellNames{lt.torsional.cylinder, lt.torsional.bottom, lt.torsional.top}
                                : CylinderCellNames{lt.oedometer.cylinder, lt.oedometer.bottom, lt.oedometer.top},
                      "labtest.");
}

constexpr double kMinCylinderAspect = 0.5, kMaxCylinderAspect = 3;  // -, height / diameter

// The triaxial test's cylindrical cell: as the oedometer's, with its axis along z (the axial
// stress and strain are z's, as in the box).
void check_element_cylinder(const SceneConfig& scene) {
  const labtest::LabtestConfig& lt = *scene.labtest;
  if (lt.kind != labtest::LabtestKind::triaxial)
    throw_error(scene.source, "labtest.cell.shape",
                "a cylinder cell is for kind triaxial only (" + std::string(labtest::kind_name(lt.kind)) +
                    " needs a box: plane strain has flat sides)");
  const labtest::CylinderCellConfig& y = lt.cylinder_cell;
  check_cylinder_cell(scene, CylinderCellNames{y.cylinder, y.bottom, y.top}, "labtest.cell.");
  const auto& c = std::get<CylinderWall>(find_wall(scene, y.cylinder)->geometry);
  const Vec3 axis = to_vec3(c.axis_direction).normalized();
  if (std::abs(std::abs(axis.z()) - 1) > 1e-9)
    throw_error(scene.source, "labtest.cell.cylinder",
                "cylinder '" + y.cylinder + "' must have its axis along z (axis_direction (0, 0, 1)); got " +
                    format_vec3(c.axis_direction));
  // A squat sample is held by its platens (their end restraint reaches across it), a slender one
  // buckles; lab practice is H/D = 1 to 2.5.
  const auto& top = std::get<PlaneWall>(find_wall(scene, y.top)->geometry);
  const auto& bottom = std::get<PlaneWall>(find_wall(scene, y.bottom)->geometry);
  const double h = (to_vec3(top.point) - to_vec3(bottom.point)).dot(to_vec3(bottom.normal).normalized());
  const double aspect = h / (2 * c.radius);
  if (!(aspect >= kMinCylinderAspect && aspect <= kMaxCylinderAspect))
    throw_error(scene.source, "labtest.cell.top",
                "the cell's height over diameter, " + format_number(aspect) + " (height " + format_number(h) +
                    " m between '" + y.bottom + "' and '" + y.top + "', diameter " + format_number(2 * c.radius) +
                    " m), must be in [" + format_number(kMinCylinderAspect) + ", " +
                    format_number(kMaxCylinderAspect) + "]");
}

// The footing's bin: a box wall left to the test, open at the top, that leaves at least B of bed
// on each side of the footing (closer, the walls carry part of the failure mechanism); gravity
// down the z axis, and a bed that is prepared before the footing comes.
void check_footing(const SceneConfig& scene) {
  const labtest::FootingConfig& f = scene.labtest->footing;
  const WallConfig* w = find_wall(scene, f.bin);
  if (!w) {
    std::vector<std::string> names;
    for (const WallConfig& k : scene.walls) names.push_back(k.name);
    throw_error(scene.source, "labtest.bin", "unknown wall '" + f.bin + "' (defined: " + join_quoted(names) + ")");
  }
  const auto* box = std::get_if<BoxWall>(&w->geometry);
  if (!box) throw_error(scene.source, "labtest.bin", "wall '" + f.bin + "' must be a box (the bed's bin)");
  if (!std::holds_alternative<FixedMotion>(w->motion))
    throw_error(scene.source, "labtest.bin", "wall '" + f.bin + "' must have no motion");
  const bool plane = scene.simulation.plane_strain;
  auto has = [&](BoxFace face) {
    return box->faces.empty() || std::find(box->faces.begin(), box->faces.end(), face) != box->faces.end();
  };
  // 3-D: the strip spans the box's y extent; the y faces may be another wall's (smooth sides).
  if (!has(BoxFace::xmin) || !has(BoxFace::xmax) || !has(BoxFace::zmin))
    throw_error(scene.source, "labtest.bin", "box '" + f.bin + "' must have the faces xmin, xmax, zmin");
  if (!plane && !(box->max.y > box->min.y))
    throw_error(scene.source, "labtest.bin", "box '" + f.bin + "' needs a y extent (3-D: the strip's length)");
  if (has(BoxFace::zmax))
    throw_error(scene.source, "labtest.bin",
                "box '" + f.bin + "' must be open at the top: list its faces without zmax");
  const double bin_width = box->max.x - box->min.x;
  const double clearance = 0.5 * (bin_width - f.width);
  // A relative tolerance: 0.3 m less 0.1 m, halved, is 0.0999... m in binary.
  if (clearance < f.width * (1 - 1e-9))
    throw_error(scene.source, "labtest.width",
                "footing width " + format_number(f.width) + " m leaves " + format_number(clearance) +
                    " m to each wall of bin '" + f.bin + "' (x from " + format_number(box->min.x) + " to " +
                    format_number(box->max.x) + " m); at least B on each side is needed (allowed: width at most " +
                    format_number(bin_width / 3) + " m, a third of the bin's width)");
  const Vec3Config& g = scene.simulation.gravity;
  if (!(g.x == 0 && g.y == 0 && g.z < 0))
    throw_error(scene.source, "simulation.gravity",
                "the footing test needs gravity along -z (the bed's own weight sets q_u = 0.5 gamma B N_gamma); got " +
                    format_vec3(g));
  if (!scene.deposition.enabled && !scene.preparation.enabled && scene.bed_file.empty())
    throw_error(scene.source, "labtest.kind",
                "footing needs a prepared bed: a deposition or preparation section, or particles from a bed file");
}

// The direct shear cap: a fixed plane facing down (-z) into the box, below the upper half's rim
// and above the lower half's floor.
void check_direct_shear_walls(const SceneConfig& scene) {
  const labtest::DirectShearConfig& d = scene.labtest->direct_shear;
  const WallConfig* w = find_wall(scene, d.top);
  if (!w) {
    std::vector<std::string> names;
    for (const WallConfig& x : scene.walls) names.push_back(x.name);
    throw_error(scene.source, "labtest.top", "unknown wall '" + d.top + "' (defined: " + join_quoted(names) + ")");
  }
  if (!std::holds_alternative<FixedMotion>(w->motion))
    throw_error(scene.source, "labtest.top", "wall '" + d.top + "' must have no motion: the lab test drives the cap");
  const auto* p = std::get_if<PlaneWall>(&w->geometry);
  if (!p) throw_error(scene.source, "labtest.top", "wall '" + d.top + "' must be a plane");
  if (to_vec3(p->normal).normalized().z() > -1 + 1e-9)
    throw_error(scene.source, "labtest.top", "plane '" + d.top + "' must face down into the box (normal (0, 0, -1))");
  const double rim = d.box.lower_height + d.gap + d.box.upper_height;
  if (p->point.z <= d.box.lower_height + d.gap || p->point.z >= rim)
    throw_error(scene.source, "labtest.top",
                "plane '" + d.top + "' at z = " + format_number(p->point.z) +
                    " m must lie inside the upper half, above the shear plane and below its rim (allowed: (" +
                    format_number(d.box.lower_height + d.gap) + ", " + format_number(rim) + ") m)");
  if (scene.simulation.plane_strain)
    throw_error(scene.source, "labtest.kind", "direct_shear needs a 3-D sample (simulation.plane_strain is true)");
}

// The repose test's floor: a fixed plane facing up (+z) under the tube; gravity down z, a 3-D
// scene, and a deposition that fills the tube.
void check_repose(const SceneConfig& scene) {
  const labtest::ReposeConfig& r = scene.labtest->repose;
  const WallConfig* w = find_wall(scene, r.floor);
  if (!w) {
    std::vector<std::string> names;
    for (const WallConfig& x : scene.walls) names.push_back(x.name);
    throw_error(scene.source, "labtest.floor", "unknown wall '" + r.floor + "' (defined: " + join_quoted(names) + ")");
  }
  if (!std::holds_alternative<FixedMotion>(w->motion) ||
      Vec3(w->angular_velocity.x, w->angular_velocity.y, w->angular_velocity.z).squaredNorm() > 0)
    throw_error(scene.source, "labtest.floor", "wall '" + r.floor + "' must have no motion");
  const auto* p = std::get_if<PlaneWall>(&w->geometry);
  if (!p) throw_error(scene.source, "labtest.floor", "wall '" + r.floor + "' must be a plane");
  if (to_vec3(p->normal).normalized().z() < 1 - 1e-9)
    throw_error(scene.source, "labtest.floor", "plane '" + r.floor + "' must face up (normal (0, 0, 1))");
  const Vec3Config& g = scene.simulation.gravity;
  if (!(g.x == 0 && g.y == 0 && g.z < 0))
    throw_error(scene.source, "simulation.gravity",
                "the repose test needs gravity along -z (the heap's slope is measured from the horizontal); got " +
                    format_vec3(g));
  if (scene.simulation.plane_strain)
    throw_error(scene.source, "labtest.kind", "repose needs a 3-D sample (simulation.plane_strain is true)");
  if (!scene.deposition.enabled)
    throw_error(scene.source, "labtest.kind", "repose fills its tube by the scene's deposition: add a deposition section");
}

// The cell must be a box wall with all six faces, left to the test to drive.
void check_labtest_cell(const SceneConfig& scene) {
  const labtest::LabtestConfig& c = *scene.labtest;
  if (c.kind == labtest::LabtestKind::oedometer || c.kind == labtest::LabtestKind::torsional_shear)
    return check_oedometer_walls(scene);
  if (c.kind == labtest::LabtestKind::footing) return check_footing(scene);
  if (c.kind == labtest::LabtestKind::direct_shear) return check_direct_shear_walls(scene);
  if (c.kind == labtest::LabtestKind::repose) return check_repose(scene);
  if (c.cell_shape == labtest::CellShape::cylinder) return check_element_cylinder(scene);
  for (const WallConfig& w : scene.walls) {
    if (w.name != c.cell) continue;
    const auto* box = std::get_if<BoxWall>(&w.geometry);
    if (!box || !(box->faces.empty() || box->faces.size() == 6))
      throw_error(scene.source, "labtest.cell",
                  "wall '" + c.cell + "' must be a box with all six faces (the sample's cell)");
    if (!std::holds_alternative<FixedMotion>(w.motion))
      throw_error(scene.source, "labtest.cell",
                  "wall '" + c.cell + "' must have no motion: the lab test drives its faces");
    if (c.kind == labtest::LabtestKind::triaxial && scene.simulation.plane_strain)
      throw_error(scene.source, "labtest.kind",
                  "triaxial needs a 3-D sample (simulation.plane_strain is true; use kind: biaxial)");
    return;
  }
  std::vector<std::string> names;
  for (const WallConfig& w : scene.walls) names.push_back(w.name);
  throw_error(scene.source, "labtest.cell",
              "unknown wall '" + c.cell + "' (defined: " + join_quoted(names) + ")");
}

// Sleeping freezes grains that are at rest; where the whole sample deforms slowly, or where a
// model the sleeping step does not carry is used, it would be a silent wrong answer.
// A preset's sleeping (SimulationConfig::sleep_from_preset) is dropped there instead, with a note,
// and applies to digs only (scenes with tools).
void check_sleep(SceneConfig& scene) {
  SimulationConfig& sim = scene.simulation;
  if (!sim.sleep.enabled) return;
  if (sim.sleep_from_preset && scene.tools.empty()) {
    sim.sleep.enabled = false;
    return;
  }
  const auto refuse = [&](const std::string& key, const std::string& why) {
    if (!sim.sleep.enabled) return;  // a preset's, dropped for an earlier reason
    if (sim.sleep_from_preset) {
      sim.sleep.enabled = false;
      sim.preset_note += std::string("preset ") + preset_name(sim.preset) + ": sleeping grains not applied: " + key +
                         ": " + why + "\n";
      return;
    }
    throw_error(scene.source, "simulation.sleep", "sleeping grains cannot be used with " + key + ": " + why);
  };
  if (scene.labtest)
    refuse("labtest", "a lab test deforms its whole sample, slowly, and a sleeping grain would not follow it");
  if (scene.simulation.plane_strain) refuse("simulation.plane_strain", "not supported yet");
  for (std::size_t k = 0; k < scene.interactions.size(); ++k) {
    const InteractionConfig& ic = scene.interactions[k];
    const std::string key = "interactions." + std::to_string(k);
    if (ic.bond) refuse(key + ".bond", "bonded grains are not supported yet");
    if (ic.cohesion.model == CohesionModel::capillary)
      refuse(key + ".cohesion", "capillary bridges act between separated sleepers, which are not evaluated");
  }
  for (std::size_t k = 0; k < scene.particles.size(); ++k)
    if (std::holds_alternative<ClumpParticles>(scene.particles[k]))
      refuse("particles." + std::to_string(k) + " (clumps)", "clumps are not supported yet");
}

// "dir/settle.yaml" -> "settle".
std::string default_name(const std::string& source) {
  const auto slash = source.find_last_of("/\\");
  std::string base = slash == std::string::npos ? source : source.substr(slash + 1);
  const auto dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  return base;
}

SceneConfig read_scene(const Value& root) {
  if (!root.node().IsMap()) {
    throw_error(root.source(), "", "expected a map at the top level, got " + describe(root.node()));
  }
  MapReader m(root);
  ParseState state;
  {
    const auto slash = root.source().find_last_of('/');
    if (slash != std::string::npos) state.base_dir = slash == 0 ? "/" : root.source().substr(0, slash);
  }
  SceneConfig scene;
  scene.source = root.source();
  const auto name = m.find("name");
  scene.name = name ? name->name() : default_name(root.source());
  scene.materials = read_materials(m.get("materials"), state);
  if (const auto v = m.find("interactions")) scene.interactions = read_interactions(*v, state);
  scene.domain = read_domain(m.get("domain"));
  const auto particles = m.find("particles");
  if (particles && particles->node().IsMap()) {
    read_bed_source(*particles, state, scene);
  } else if (particles) {
    for (const Value& item : particles->list()) scene.particles.push_back(read_particle_source(item, state));
  }
  if (const auto v = m.find("walls")) scene.walls = read_walls(*v, state);
  if (const auto v = m.find("tools")) scene.tools = read_tools(*v, state);
  scene.simulation = read_simulation(m.get("simulation"));
  if (const auto v = m.find("deposition")) scene.deposition = read_deposition(*v);
  std::optional<Value> target_porosity;
  if (const auto v = m.find("preparation")) scene.preparation = read_preparation(*v, target_porosity);
  if (const auto v = m.find("outputs")) scene.outputs = read_outputs(*v);
  if (const auto v = m.find("labtest")) scene.labtest = read_labtest(*v, state);
  m.finish();
  // Before the checks below, which then see the grains and stiffnesses that will run.
  apply_model_reduction(scene);

  if (scene.particles.empty() && scene.bed_file.empty())
    throw_error(scene.source, "particles", "scene has no particles");
  check_pairs_covered(scene, state);
  // A capillary bridge is evaluated between separated particles only; against a wall or tool
  // it would act in contact and vanish on parting, a jump that creates energy.
  for (std::size_t k = 0; k < scene.interactions.size(); ++k) {
    const InteractionConfig& ic = scene.interactions[k];
    if (ic.cohesion.model != CohesionModel::capillary) continue;
    for (const auto* list : {&state.wall_materials, &state.tool_materials}) {
      for (const auto& name : {ic.material_a, ic.material_b}) {
        if (std::find(list->begin(), list->end(), name) != list->end())
          throw_error(scene.source, "interactions." + std::to_string(k) + ".cohesion",
                      "capillary cohesion acts between particles only, but material '" + name +
                          "' is used by a " + (list == &state.wall_materials ? "wall" : "tool"));
      }
    }
  }
  check_spheres_in_domain(scene, state);
  check_spheres_disjoint(scene, state);
  check_plane_strain(scene);
  if (target_porosity) check_target_porosity(scene, *target_porosity);
  if (scene.labtest) check_labtest_cell(scene);
  check_sleep(scene);
  // Said where the run starts, not only by `soil_dem check`: the run is slower than asked.
  if (!scene.simulation.preset_note.empty())
    std::fprintf(stderr, "warning: %s: %s", scene.source.c_str(), scene.simulation.preset_note.c_str());
  return scene;
}

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw_error(source, "",
                "line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1) +
                    ": malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw_error(source, "", "malformed YAML: " + e.msg);
  }
}

}  // namespace

SceneConfig parse_scene_text(const std::string& yaml_text, const std::string& source_name,
                             const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml(yaml_text, source_name);
  if (!root.IsDefined() || root.IsNull()) throw_error(source_name, "", "scene is empty");
  try {
    for (const std::string& o : overrides) apply_override(root, o, source_name);
    return read_scene(Value(root, "", &source_name));
  } catch (const YAML::Exception& e) {
    // Not expected (the readers avoid throwing yaml-cpp calls); keep the source in the message.
    throw_error(source_name, "", std::string("YAML error: ") + e.what());
  }
}

SceneConfig load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_error(path, "", std::string("cannot open scene file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw_error(path, "", "cannot read scene file");
  return parse_scene_text(text.str(), path, overrides);
}

}  // namespace soil_dem::scene
