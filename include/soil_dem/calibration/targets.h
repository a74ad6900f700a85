// The targets file of `soil_dem calibrate` (docs/calibration.md): which scene and lab test, which
// micro parameters (scene key paths, as with --set) are free within which bounds, which macro
// properties must reach which figures, and how NLopt searches. Parsed and validated once, like a
// scene: every problem names the file, the key path and the allowed range.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace soil_dem::calibration {

// The macro properties a lab test reports per confining pressure (its <kind>_properties.csv).
enum class Property { phi_peak_deg, phi_residual_deg, e50_Pa, q_peak_Pa, psi_deg };
const char* property_name(Property p);
const std::vector<Property>& all_properties();

enum class ParameterScale { linear, log };

struct Parameter {
  std::string name;  // label in the history and the report
  std::string key;   // scene key path, applied as --set key=value
  double min = 0, max = 0;  // bounds in the key's own unit; log scale needs min > 0
  ParameterScale scale = ParameterScale::linear;
  // First guess. None: from the bracket (the target interpolated between the bounds' figures,
  // docs/calibration.md), or the middle of the range when there is no bracket.
  std::optional<double> initial;
};

struct Target {
  Property property = Property::phi_peak_deg;
  double value = 0;      // the property's unit (deg or Pa)
  double tolerance = 0;  // same unit, (0, inf): reached when |figure - value| <= tolerance
  // Pa; none: the mean of the property over every confining pressure of the scene.
  std::optional<double> confining_pressure;
};

struct OptimiserConfig {
  std::string algorithm = "LN_BOBYQA";  // NLopt derivative-free local algorithm
  int max_evaluations = 20;             // [1, 1000], bracket runs included
  double x_tolerance = 1e-3;            // -, relative to each parameter's range
};

struct TargetsConfig {
  std::string source;      // the targets file, for messages
  std::string scene;       // path of the base scene (relative paths from the targets file)
  std::string test;        // triaxial or biaxial
  std::vector<std::string> sets;  // fixed --set overrides applied to every run
  int threads = 1;         // [1, 64] threads per lab-test run
  std::vector<Parameter> parameters;  // 1 to 3
  std::vector<Target> targets;        // at least 1
  OptimiserConfig optimiser;
  bool bracket = true;  // evaluate the bounds first (reachability and first guess)
};

// Throws soil_dem::Error naming the file and key on any problem (unknown keys included).
TargetsConfig parse_targets_text(const std::string& yaml_text, const std::string& source_name);
TargetsConfig load_targets_file(const std::string& path);

}  // namespace soil_dem::calibration
