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

const char* property_name(Property p) {
  switch (p) {
    case Property::phi_peak_deg: return "phi_peak_deg";
    case Property::phi_residual_deg: return "phi_residual_deg";
    case Property::e50_Pa: return "e50_Pa";
    case Property::q_peak_Pa: return "q_peak_Pa";
    case Property::psi_deg: return "psi_deg";
  }
  return "?";
}

const std::vector<Property>& all_properties() {
  static const std::vector<Property> all = {Property::phi_peak_deg, Property::phi_residual_deg, Property::e50_Pa,
                                            Property::q_peak_Pa, Property::psi_deg};
  return all;
}

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

class Node {
 public:
  Node(YAML::Node n, std::string path, const std::string& source) : n_(std::move(n)), path_(std::move(path)), src_(source) {}

  [[noreturn]] void fail(const std::string& msg) const {
    throw Error(src_ + (path_.empty() ? "" : ": " + path_) + ": " + msg);
  }
  Node at(const std::string& key) const { return Node(n_[key], path_.empty() ? key : path_ + "." + key, src_); }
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

Target read_target(const Node& n) {
  n.allow({"property", "value", "tolerance", "confining_pressure"});
  Target t;
  const std::string name = n.at("property").string();
  bool found = false;
  std::string allowed;
  for (Property p : all_properties()) {
    allowed += (allowed.empty() ? "" : ", ") + std::string(property_name(p));
    if (name == property_name(p)) {
      t.property = p;
      found = true;
    }
  }
  if (!found) n.at("property").fail("unknown value '" + name + "' (allowed: " + allowed + ")");
  const bool angle = t.property == Property::phi_peak_deg || t.property == Property::phi_residual_deg ||
                     t.property == Property::psi_deg;
  // A friction angle is in [0, 90) deg for any cohesionless material; a modulus or strength is positive.
  if (t.property == Property::psi_deg) t.value = n.at("value").number(-90, 90, true);
  else if (angle) t.value = n.at("value").number(0, 90, true);
  else t.value = n.at("value").number(0, kInf, true);
  t.tolerance = n.at("tolerance").number(0, kInf, true);
  if (n.at("confining_pressure").present()) t.confining_pressure = n.at("confining_pressure").number(0, kInf, true);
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
  r.allow({"scene", "test", "set", "threads", "parameters", "targets", "optimiser", "bracket"});
  c.scene = r.at("scene").string();
  c.test = r.at("test").string();
  if (c.test != "triaxial" && c.test != "biaxial")
    r.at("test").fail("unknown value '" + c.test + "' (allowed: triaxial, biaxial)");
  if (r.at("set").present())
    for (const Node& s : r.at("set").list(0, 1000)) {
      const std::string v = s.string();
      if (v.find('=') == std::string::npos) s.fail("expected key.path=value, got '" + v + "'");
      c.sets.push_back(v);
    }
  if (r.at("threads").present()) c.threads = r.at("threads").integer(1, 64);
  for (const Node& p : r.at("parameters").list(1, 3)) c.parameters.push_back(read_parameter(p));
  for (std::size_t i = 0; i < c.parameters.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.parameters[i].key == c.parameters[j].key || c.parameters[i].name == c.parameters[j].name)
        r.at("parameters").at(std::to_string(i)).fail("same name or key as parameters." + std::to_string(j));
  for (const Node& t : r.at("targets").list(1, 10)) c.targets.push_back(read_target(t));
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

TargetsConfig load_targets_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the targets file");
  std::stringstream ss;
  ss << in.rdbuf();
  TargetsConfig c = parse_targets_text(ss.str(), path);
  const std::filesystem::path scene(c.scene);
  if (scene.is_relative()) c.scene = (std::filesystem::path(path).parent_path() / scene).lexically_normal().string();
  if (!std::filesystem::exists(c.scene)) throw Error(path + ": scene: file '" + c.scene + "' not found");
  return c;
}

}  // namespace soil_dem::calibration
