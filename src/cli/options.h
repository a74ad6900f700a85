// Minimal option parsing shared by the subcommands: positional arguments plus --name value pairs.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace soil_dem::cli {

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> options;  // repeated options keep every value

  bool has(const std::string& name) const { return options.count(name) > 0; }
  std::string value(const std::string& name, const std::string& fallback) const {
    auto it = options.find(name);
    return it == options.end() ? fallback : it->second.back();
  }
  long integer(const std::string& name, long fallback, long min_value) const;
};

// Throws std::invalid_argument naming the option when an option is unknown or lacks its value.
// `known` options take a value; `flags` take none (has() tells whether they were given).
ParsedArgs parse_args(const std::vector<std::string>& args, const std::vector<std::string>& known,
                      const std::vector<std::string>& flags = {});

}  // namespace soil_dem::cli
