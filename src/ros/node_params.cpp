#include "node_params.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <fstream>
#include <sstream>

#include <XmlRpcValue.h>
#include <ros/param.h>

namespace soil_dem::ros_node {

namespace {

std::string full(const ros::NodeHandle& pnh, const std::string& name) { return pnh.resolveName(name); }

std::string type_name(XmlRpc::XmlRpcValue::Type t) {
  switch (t) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a dictionary";
    default: return "an unsupported type";
  }
}

class Reader {
 public:
  Reader(const ros::NodeHandle& pnh, NodeParams& out) : pnh_(pnh), out_(out) {}

  bool get_value(const std::string& name, XmlRpc::XmlRpcValue& v) {
    if (!pnh_.hasParam(name)) return false;
    pnh_.getParam(name, v);
    return true;
  }

  double number(const std::string& name, double fallback, double lo, double hi, bool lo_open = false) {
    XmlRpc::XmlRpcValue v;
    double d = fallback;
    if (get_value(name, v)) {
      if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) d = static_cast<double>(v);
      else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) d = static_cast<int>(v);
      else throw ParamError(full(pnh_, name) + ": must be a number, got " + type_name(v.getType()));
    }
    if (!std::isfinite(d) || d < lo || d > hi || (lo_open && d == lo)) {
      std::ostringstream os;
      os << full(pnh_, name) << ": value " << d << " is out of range " << (lo_open ? "(" : "[") << lo << ", " << hi
         << "]";
      throw ParamError(os.str());
    }
    record(name, d);
    return d;
  }

  int integer(const std::string& name, int fallback, int lo, int hi) {
    XmlRpc::XmlRpcValue v;
    int i = fallback;
    if (get_value(name, v)) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeInt)
        throw ParamError(full(pnh_, name) + ": must be an integer, got " + type_name(v.getType()));
      i = static_cast<int>(v);
    }
    if (i < lo || i > hi)
      throw ParamError(full(pnh_, name) + ": value " + std::to_string(i) + " is out of range [" + std::to_string(lo) +
                       ", " + std::to_string(hi) + "]");
    record(name, i);
    return i;
  }

  bool boolean(const std::string& name, bool fallback) {
    XmlRpc::XmlRpcValue v;
    bool b = fallback;
    if (get_value(name, v)) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
        throw ParamError(full(pnh_, name) + ": must be true or false, got " + type_name(v.getType()));
      b = static_cast<bool>(v);
    }
    record(name, b ? "true" : "false");
    return b;
  }

  std::string string(const std::string& name, const std::string& fallback) {
    XmlRpc::XmlRpcValue v;
    std::string s = fallback;
    if (get_value(name, v)) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
        throw ParamError(full(pnh_, name) + ": must be a string, got " + type_name(v.getType()));
      s = static_cast<std::string>(v);
    }
    record(name, s);
    return s;
  }

  std::vector<std::string> string_list(const std::string& name) {
    XmlRpc::XmlRpcValue v;
    std::vector<std::string> out;
    if (get_value(name, v)) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeArray)
        throw ParamError(full(pnh_, name) + ": must be a list of strings, got " + type_name(v.getType()));
      for (int k = 0; k < v.size(); ++k) {
        if (v[k].getType() != XmlRpc::XmlRpcValue::TypeString)
          throw ParamError(full(pnh_, name) + "[" + std::to_string(k) + "]: must be a string, got " +
                           type_name(v[k].getType()));
        out.push_back(static_cast<std::string>(v[k]));
      }
    }
    std::string joined;
    for (const auto& s : out) joined += (joined.empty() ? "" : "; ") + s;
    record(name, joined);
    return out;
  }

  template <class T>
  void record(const std::string& name, const T& value) {
    std::ostringstream os;
    os.precision(17);
    os << value;
    out_.as_read.emplace_back(name, os.str());
  }

 private:
  const ros::NodeHandle& pnh_;
  NodeParams& out_;
};

std::string read_file(const std::string& path, const std::string& param) {
  std::ifstream in(path);
  if (!in) throw ParamError(param + ": cannot read URDF file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

NodeParams load_node_params(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) {
  NodeParams p;
  Reader r(pnh, p);
  p.scene = r.string("scene", "");
  if (p.scene.empty()) throw ParamError(full(pnh, "scene") + ": required (path of the scene YAML file)");
  p.scene_overrides = r.string_list("scene_overrides");
  p.preset = r.string("preset", "");
  if (!p.preset.empty()) {
    static const char* const kPresets[] = {"accurate", "balanced", "interactive", "none"};
    if (std::find(std::begin(kPresets), std::end(kPresets), p.preset) == std::end(kPresets))
      throw ParamError(full(pnh, "preset") + ": '" + p.preset +
                       "' is not a preset (allowed: accurate, balanced, interactive, none)");
    p.scene_overrides.insert(p.scene_overrides.begin(), "simulation.preset=" + p.preset);
  }

  std::string key;
  const std::string urdf_file = r.string("urdf_file", "");
  if (nh.searchParam("robot_description", key)) {
    if (!nh.getParam(key, p.urdf_xml) || p.urdf_xml.empty())
      throw ParamError(key + ": must be the URDF text (a non-empty string)");
    p.urdf_source = key;
    p.urdf_choice = "the parameter " + key + (urdf_file.empty() ? std::string() :
                    " (it wins over " + full(pnh, "urdf_file") + " = " + urdf_file + ", which is ignored)");
  } else if (!urdf_file.empty()) {
    p.urdf_xml = read_file(urdf_file, full(pnh, "urdf_file"));
    p.urdf_source = urdf_file;
    p.urdf_choice = full(pnh, "urdf_file") + " = " + urdf_file + " (no robot_description)";
  } else {
    p.urdf_choice = "the scene's robot.urdf (no robot_description, no ~urdf_file)";
  }
  p.bucket_link = r.string("bucket_link", "");

  XmlRpc::XmlRpcValue q;
  if (pnh.getParam("initial_joint_positions", q)) {
    if (q.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw ParamError(full(pnh, "initial_joint_positions") + ": must be a dictionary {joint: position}, got " +
                       type_name(q.getType()));
    for (auto it = q.begin(); it != q.end(); ++it) {
      double v = 0;
      if (it->second.getType() == XmlRpc::XmlRpcValue::TypeDouble) v = static_cast<double>(it->second);
      else if (it->second.getType() == XmlRpc::XmlRpcValue::TypeInt) v = static_cast<int>(it->second);
      else
        throw ParamError(full(pnh, "initial_joint_positions") + "/" + it->first + ": must be a number, got " +
                         type_name(it->second.getType()));
      if (!std::isfinite(v)) throw ParamError(full(pnh, "initial_joint_positions") + "/" + it->first + ": not finite");
      p.initial_joint_names.push_back(it->first);
      p.initial_joint_positions.push_back(v);
    }
  }

  const double inf = std::numeric_limits<double>::infinity();
  p.command_topic = r.string("command_topic", p.command_topic);
  if (p.command_topic.empty()) throw ParamError(full(pnh, "command_topic") + ": must not be empty");
  p.enforce_velocity_limits = r.boolean("enforce_velocity_limits", p.enforce_velocity_limits);
  p.max_start_delay = r.number("max_start_delay", p.max_start_delay, 0, inf);
  p.use_sim_time = false;
  nh.getParam("/use_sim_time", p.use_sim_time);
  p.wrench_rate = r.number("wrench_rate", p.wrench_rate, 0, 1e6, true);
  p.publish_world_wrench = r.boolean("publish_world_wrench", p.publish_world_wrench);
  p.fill_rate = r.number("fill_rate", p.fill_rate, 0, 1e6, true);
  p.energy_rate = r.number("energy_rate", p.energy_rate, 0, 1e6, true);
  p.joint_state_rate = r.number("joint_state_rate", p.joint_state_rate, 0, 1e6, true);
  p.clock_rate = r.number("clock_rate", p.clock_rate, 0, 1e6, true);
  p.publish_clock = r.boolean("publish_clock", p.publish_clock);
  p.viz_rate = r.number("viz_rate", p.viz_rate, 0, 1000);
  p.viz_mode = r.string("viz_mode", p.viz_mode);
  if (p.viz_mode != "cloud" && p.viz_mode != "markers" && p.viz_mode != "both")
    throw ParamError(full(pnh, "viz_mode") + ": '" + p.viz_mode + "' is not one of cloud, markers, both");
  p.viz_max_speed = r.number("viz_max_speed", p.viz_max_speed, 0, inf, true);
  p.real_time_factor = r.number("real_time_factor", p.real_time_factor, 0, 1e6);
  p.start_paused = r.boolean("start_paused", p.start_paused);
  p.max_sim_time = r.number("max_sim_time", p.max_sim_time, 0, inf);
  p.log_file = r.string("log_file", p.log_file);
  p.log_interval = r.number("log_interval", p.log_interval, 0, inf, true);
  p.log_series_rate = r.number("log_series_rate", p.log_series_rate, 0, 1e6, true);
  p.log_compression = r.integer("log_compression", p.log_compression, 0, 9);
  p.diagnostics_period = r.number("diagnostics_period", p.diagnostics_period, 0, inf, true);
  p.threads = r.integer("threads", p.threads, 0, 1024);

  // A misspelt parameter would silently keep its default: every private parameter must be known.
  std::vector<std::string> names;
  if (ros::param::getParamNames(names)) {
    const std::string prefix = pnh.getNamespace() + "/";
    for (const std::string& n : names) {
      if (n.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string first = n.substr(prefix.size(), n.find('/', prefix.size()) - prefix.size());
      bool known = first == "initial_joint_positions";
      for (const auto& kv : p.as_read) known = known || kv.first == first;
      if (!known) {
        std::string allowed = "initial_joint_positions";
        for (const auto& kv : p.as_read) allowed += ", " + kv.first;
        throw ParamError(prefix + first + ": unknown parameter (allowed: " + allowed + ")");
      }
    }
  }
  return p;
}

}  // namespace soil_dem::ros_node
