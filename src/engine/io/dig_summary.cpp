#include "soil_dem/io/dig_summary.h"

#include <fstream>

#include <yaml-cpp/yaml.h>

#include "soil_dem/core/types.h"

namespace soil_dem::io {

void write_dig_summary(const std::string& path, const std::vector<std::string>& tool_names,
                       const std::vector<metrics::DigFigures>& figures) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::Comment("soil_dem dig figures (include/soil_dem/metrics/dig_metrics.h); SI units, named in the keys");
  out << YAML::BeginMap << YAML::Key << "tools" << YAML::Value << YAML::BeginMap;
  for (std::size_t k = 0; k < figures.size() && k < tool_names.size(); ++k) {
    out << YAML::Key << tool_names[k] << YAML::Value << YAML::BeginMap;
    for (const auto& [name, value] : figures[k].named()) out << YAML::Key << name << YAML::Value << value;
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  std::ofstream f(path);
  f << out.c_str() << "\n";
  if (!f) throw Error("cannot write the dig summary '" + path + "'");
}

}  // namespace soil_dem::io
