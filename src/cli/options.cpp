#include "options.h"

#include <algorithm>

namespace soil_dem::cli {

ParsedArgs parse_args(const std::vector<std::string>& args, const std::vector<std::string>& known,
                      const std::vector<std::string>& flags) {
  ParsedArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      out.positional.push_back(a);
      continue;
    }
    std::string name = a.substr(2), val;
    if (std::find(flags.begin(), flags.end(), name) != flags.end()) {
      out.options[name].push_back("");
      continue;
    }
    const auto eq = name.find('=');
    if (eq != std::string::npos && name.substr(0, eq) != "set") {
      val = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (eq != std::string::npos) {
      throw std::invalid_argument("write --set key.path=value with a space after --set");
    } else {
      if (i + 1 >= args.size()) throw std::invalid_argument("option --" + name + " needs a value");
      val = args[++i];
    }
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw std::invalid_argument("unknown option --" + name);
    out.options[name].push_back(val);
  }
  return out;
}

long ParsedArgs::integer(const std::string& name, long fallback, long min_value) const {
  if (!has(name)) return fallback;
  const std::string v = value(name, "");
  std::size_t used = 0;
  long x = 0;
  try {
    x = std::stol(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty())
    throw std::invalid_argument("option --" + name + ": expected an integer, got '" + v + "'");
  if (x < min_value)
    throw std::invalid_argument("option --" + name + ": value " + v + " is below the minimum " +
                                std::to_string(min_value));
  return x;
}

}  // namespace soil_dem::cli
