// The targets file of `soil_dem calibrate` (docs/calibration.md): which lab tests (kind, scene,
// fixed overrides), which micro parameters (scene key paths, as with --set) are free within which
// bounds, which macro properties of which test must reach which figures, and how NLopt searches.
// Parsed and validated once, like a scene: every problem names the file, the key path and the
// allowed range.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soil_dem/calibration/properties.h"

namespace soil_dem::calibration {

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

// One lab test an evaluation runs: `soil_dem labtest KIND SCENE` with the file's and the test's
// --set overrides and the parameters' values (split into one run per confining pressure for the
// element tests).
struct TestSpec {
  std::string name;   // what targets call it; default the kind
  std::string kind;   // a kind of the property table (calibration_kinds())
  std::string scene;  // path of its base scene (relative paths from the targets file)
  std::vector<std::string> sets;  // its own fixed overrides, after the file's `set`
};

struct Target {
  const PropertySpec* property = nullptr;  // of its test's kind
  double value = 0;      // the property's unit
  double tolerance = 0;  // same unit, (0, inf): reached when |figure - value| <= tolerance
  // The property's condition (confining pressure in Pa, strain amplitude): none for a property
  // without one, or the mean over the scene's pressures.
  std::optional<double> condition;
  std::size_t test = 0;  // index into TargetsConfig::tests
};

struct OptimiserConfig {
  std::string algorithm = "LN_BOBYQA";  // NLopt derivative-free local algorithm
  int max_evaluations = 20;             // [1, 1000], bracket runs included
  double x_tolerance = 1e-3;            // -, relative to each parameter's range
};

struct TargetsConfig {
  std::string source;      // the targets file, for messages
  std::vector<TestSpec> tests;    // 1 to 8; from `scene` and `test` in the one-test form
  bool test_list = false;         // the file has `tests:` (else the one-test form)
  std::vector<std::string> sets;  // fixed --set overrides applied to every run of every test
  int threads = 1;         // [1, 64] threads per lab-test run
  std::vector<Parameter> parameters;  // 1 to 3
  std::vector<Target> targets;        // at least 1
  OptimiserConfig optimiser;
  bool bracket = true;  // evaluate the bounds first (reachability and first guess)
};

// "phi_peak_deg 33 +- 0.3 at 100 kPa", prefixed by the test's name when the file has several.
std::string target_text(const TargetsConfig& cfg, const Target& t);

// Throws soil_dem::Error naming the file and key on any problem (unknown keys included).
TargetsConfig parse_targets_text(const std::string& yaml_text, const std::string& source_name);
TargetsConfig load_targets_file(const std::string& path);

}  // namespace soil_dem::calibration
