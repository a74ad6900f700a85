// Targets file -> TargetsConfig. A small reader of its own (the scene loader's is private to it)
// that keeps the scene loader's message form: "<file>: <key.path>: <problem>".
#include "soil_dem/calibration/targets.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::calibration {

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string short_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}

class Node {
 public:
  Node(YAML::Node n, std::string path, const std::string& source) : n_(std::move(n)), path_(std::move(path)), src_(source) {}

  [[noreturn]] void fail(const std::string& msg) const {
    throw Error(src_ + (path_.empty() ? "" : ": " + path_) + ": " + msg);
  }
  // A list's items by index, so that a message can name "tests.1.name"; anything else that is
  // not a map has no children (an absent node: "missing required key").
  Node at(const std::string& key) const {
    const std::string path = path_.empty() ? key : path_ + "." + key;
    if (n_.IsMap()) return Node(n_[key], path, src_);
    if (n_.IsSequence() && !key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
      const std::size_t i = std::stoul(key);
      if (i < n_.size()) return Node(n_[i], path, src_);
    }
    return Node(YAML::Node(), path, src_);
  }
  bool present() const { return n_.IsDefined() && !n_.IsNull(); }
  const std::string& path() const { return path_; }

  // Unknown keys are errors: a misspelt key would otherwise silently keep its default.
  void allow(const std::vector<std::string>& keys) const {
    if (!n_.IsMap()) fail("expected a map");
    for (auto it = n_.begin(); it != n_.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
        std::string allowed;
        for (const auto& a : keys) allowed += (allowed.empty() ? "" : ", ") + a;
        at(k).fail("unknown key (allowed: " + allowed + ")");
      }
    }
  }
  double number(double lo, double hi, bool lo_open) const {
    if (!present()) fail("missing required key");
    if (!n_.IsScalar()) fail("expected a number");
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(n_.Scalar(), &used);
      if (used != n_.Scalar().size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      fail("expected a number, got '" + n_.Scalar() + "'");
    }
    if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi)
      fail("value " + num(v) + " is out of range " + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
           (std::isinf(hi) ? ")" : "]"));
    return v;
  }
  int integer(int lo, int hi) const {
    const double v = number(lo, hi, false);
    if (v != std::floor(v)) fail("expected an integer, got " + num(v));
    return static_cast<int>(v);
  }
  std::string string() const {
    if (!present()) fail("missing required key");
    if (!n_.IsScalar()) fail("expected a string");
    return n_.Scalar();
  }
  bool boolean() const {
    const std::string s = string();
    if (s == "true") return true;
    if (s == "false") return false;
    fail("expected true or false, got '" + s + "'");
  }
  std::vector<Node> list(std::size_t min_size, std::size_t max_size) const {
    if (!present()) fail("missing required key");
    if (!n_.IsSequence()) fail("expected a list");
    if (n_.size() < min_size || n_.size() > max_size)
      fail("expected " + std::to_string(min_size) + " to " + std::to_string(max_size) + " items, got " +
           std::to_string(n_.size()));
    std::vector<Node> out;
    for (std::size_t i = 0; i < n_.size(); ++i) out.emplace_back(n_[i], path_ + "." + std::to_string(i), src_);
    return out;
  }

 private:
  YAML::Node n_;
  std::string path_;
  const std::string& src_;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

Parameter read_parameter(const Node& n) {
  n.allow({"name", "key", "min", "max", "scale", "initial"});
  Parameter p;
  p.name = n.at("name").string();
  p.key = n.at("key").string();
  if (p.key.empty() || p.key.find('=') != std::string::npos) n.at("key").fail("expected a scene key path without '='");
  p.min = n.at("min").number(-kInf, kInf, false);
  p.max = n.at("max").number(-kInf, kInf, false);
  if (!(p.max > p.min)) n.at("max").fail("value " + num(p.max) + " must be above min " + num(p.min));
  if (n.at("scale").present()) {
    const std::string s = n.at("scale").string();
    if (s == "linear") p.scale = ParameterScale::linear;
    else if (s == "log") p.scale = ParameterScale::log;
    else n.at("scale").fail("unknown value '" + s + "' (allowed: linear, log)");
  }
  if (p.scale == ParameterScale::log && p.min <= 0) n.at("min").fail("value " + num(p.min) + " must be above 0 on a log scale");
  if (n.at("initial").present()) p.initial = n.at("initial").number(p.min, p.max, false);
  return p;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::vector<std::string> read_sets(const Node& n) {
  std::vector<std::string> out;
  if (!n.present()) return out;
  for (const Node& s : n.list(0, 1000)) {
    const std::string v = s.string();
    if (v.find('=') == std::string::npos) s.fail("expected key.path=value, got '" + v + "'");
    out.push_back(v);
  }
  return out;
}

std::string read_kind(const Node& n) {
  const std::string kind = n.string();
  const std::vector<std::string> kinds = calibration_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    n.fail("unknown value '" + kind + "' (allowed: " + joined(kinds) + ")");
  return kind;
}

TestSpec read_test(const Node& n) {
  n.allow({"name", "kind", "scene", "set"});
  TestSpec t;
  t.kind = read_kind(n.at("kind"));
  t.name = n.at("name").present() ? n.at("name").string() : t.kind;
  if (t.name.empty()) n.at("name").fail("expected a non-empty name");
  t.scene = n.at("scene").string();
  t.sets = read_sets(n.at("set"));
  return t;
}

Target read_target(const Node& n, const TargetsConfig& c) {
  if (!n.present()) n.fail("missing required key");
  Target t;
  if (c.test_list && n.at("test").present()) {
    const std::string name = n.at("test").string();
    std::vector<std::string> names;
    bool found = false;
    for (std::size_t i = 0; i < c.tests.size(); ++i) {
      names.push_back(c.tests[i].name);
      if (c.tests[i].name == name) {
        t.test = i;
        found = true;
      }
    }
    if (!found) n.at("test").fail("unknown value '" + name + "' (allowed: the tests' names " + joined(names) + ")");
  } else if (c.test_list && c.tests.size() > 1) {
    n.at("test").fail("missing required key (the file has " + std::to_string(c.tests.size()) + " tests)");
  }
  const std::string& kind = c.tests[t.test].kind;
  const std::string name = n.at("property").string();
  t.property = find_property(kind, name);
  if (!t.property)
    n.at("property").fail("unknown value '" + name + "' (allowed: " + joined(property_names(kind)) +
                          "; the properties of kind " + kind + ")");
  const ConditionSpec& cond = condition_spec(t.property->condition);
  // The one-test form has no `test` to name: its targets keep their old keys.
  std::vector<std::string> keys;
  if (c.test_list) keys.push_back("test");
  for (const char* k : {"property", "value", "tolerance"}) keys.push_back(k);
  if (*cond.key) keys.push_back(cond.key);
  n.allow(keys);
  t.value = n.at("value").number(t.property->min, t.property->max, true);
  t.tolerance = n.at("tolerance").number(0, kInf, true);
  if (t.property->condition == Condition::shear_strain_amplitude && (n.at(cond.key).present() || cond.required))
    t.condition = n.at(cond.key).number(0, 0.05, true);  // the torsional test's own range
  else if (*cond.key && (n.at(cond.key).present() || cond.required))
    t.condition = n.at(cond.key).number(0, kInf, true);
  return t;
}

}  // namespace

TargetsConfig parse_targets_text(const std::string& text, const std::string& source) {
  TargetsConfig c;
  c.source = source;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": line " + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  const Node r(root, "", c.source);
  r.allow({"scene", "test", "set", "threads", "parameters", "targets", "optimiser", "bracket", "tests"});
  c.test_list = r.at("tests").present();
  if (c.test_list) {
    for (const char* k : {"scene", "test"})
      if (r.at(k).present()) r.at(k).fail("not with tests (each test names its own kind and scene)");
    for (const Node& t : r.at("tests").list(1, 8)) c.tests.push_back(read_test(t));
    for (std::size_t i = 0; i < c.tests.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (c.tests[i].name == c.tests[j].name)
          r.at("tests").at(std::to_string(i)).at("name").fail("'" + c.tests[i].name + "' is also the name of tests." +
                                                              std::to_string(j) + " (give each a name)");
  } else {
    TestSpec t;
    t.scene = r.at("scene").string();
    t.kind = read_kind(r.at("test"));
    t.name = t.kind;
    c.tests.push_back(t);
  }
  c.sets = read_sets(r.at("set"));
  if (r.at("threads").present()) c.threads = r.at("threads").integer(1, 64);
  for (const Node& p : r.at("parameters").list(1, 3)) c.parameters.push_back(read_parameter(p));
  for (std::size_t i = 0; i < c.parameters.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.parameters[i].key == c.parameters[j].key || c.parameters[i].name == c.parameters[j].name)
        r.at("parameters").at(std::to_string(i)).fail("same name or key as parameters." + std::to_string(j));
  for (const Node& t : r.at("targets").list(1, 10)) c.targets.push_back(read_target(t, c));
  for (std::size_t i = 0; i < c.tests.size(); ++i) {
    bool used = false;
    for (const Target& t : c.targets) used = used || t.test == i;
    // An unused test would cost a run per evaluation for nothing.
    if (!used) r.at("tests").at(std::to_string(i)).fail("no target names the test '" + c.tests[i].name + "'");
  }
  if (r.at("optimiser").present()) {
    const Node o = r.at("optimiser");
    o.allow({"algorithm", "max_evaluations", "x_tolerance"});
    if (o.at("algorithm").present()) {
      c.optimiser.algorithm = o.at("algorithm").string();
      static const std::vector<std::string> algs = {"LN_BOBYQA", "LN_COBYLA", "LN_NELDERMEAD", "LN_SBPLX"};
      if (std::find(algs.begin(), algs.end(), c.optimiser.algorithm) == algs.end())
        o.at("algorithm").fail("unknown value '" + c.optimiser.algorithm +
                               "' (allowed: LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, LN_SBPLX)");
    }
    if (o.at("max_evaluations").present()) c.optimiser.max_evaluations = o.at("max_evaluations").integer(1, 1000);
    if (o.at("x_tolerance").present()) c.optimiser.x_tolerance = o.at("x_tolerance").number(0, 0.5, true);
  }
  if (r.at("bracket").present()) c.bracket = r.at("bracket").boolean();
  const int corners = 1 << c.parameters.size();
  if (c.bracket && corners >= c.optimiser.max_evaluations)
    r.at("optimiser").at("max_evaluations").fail("value " + std::to_string(c.optimiser.max_evaluations) +
                                               " leaves no evaluation after the bracket's " + std::to_string(corners) +
                                               " runs (at least " + std::to_string(corners + 1) + ")");
  return c;
}

std::string target_text(const TargetsConfig& cfg, const Target& t) {
  std::string s = cfg.tests.size() > 1 ? cfg.tests[t.test].name + " " : "";
  s += std::string(t.property->name) + " " + short_num(t.value) + " +- " + short_num(t.tolerance);
  if (t.condition) {
    if (t.property->condition == Condition::confining_pressure) s += " at " + short_num(*t.condition * 1e-3) + " kPa";
    else s += std::string(" at ") + condition_spec(t.property->condition).key + " " + short_num(*t.condition);
  }
  return s;
}

TargetsConfig load_targets_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the targets file");
  std::stringstream ss;
  ss << in.rdbuf();
  TargetsConfig c = parse_targets_text(ss.str(), path);
  for (std::size_t i = 0; i < c.tests.size(); ++i) {
    TestSpec& t = c.tests[i];
    const std::filesystem::path scene(t.scene);
    if (scene.is_relative()) t.scene = (std::filesystem::path(path).parent_path() / scene).lexically_normal().string();
    const std::string key = c.test_list ? "tests." + std::to_string(i) + ".scene" : "scene";
    if (!std::filesystem::exists(t.scene)) throw Error(path + ": " + key + ": file '" + t.scene + "' not found");
  }
  return c;
}

}  // namespace soil_dem::calibration
