// The macro properties `soil_dem calibrate` can fit: one table (properties.cpp), one entry per
// lab-test kind and property, saying where the figure is in the run's files and under which test
// condition (a confining pressure, a strain amplitude) it is reported. A new kind or property is
// one entry: its kind name, the file its `soil_dem labtest` run writes and the column.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/labtest/labtest_config.h"

namespace soil_dem::calibration {

// The test condition a figure is reported at, one row of the properties file each.
enum class Condition {
  none,                    // one figure per run (the mean over the file's rows)
  confining_pressure,      // Pa; exact match, the mean over the scene's pressures when a target names none
  shear_strain_amplitude,  // -; required, interpolated in log(gamma) between the measured amplitudes
};

struct ConditionSpec {
  Condition condition;
  const char* key;        // the target's key naming it ("" for none)
  const char* unit;       // its unit in messages and docs
  const char* column;     // the properties file's column that holds it
  // The scene key listing the scene's values. When `split`, each value is its own run (in
  // parallel), set through this key as a one-item list.
  const char* scene_key;
  bool split;
  bool required;          // a target must name a value
};

struct PropertySpec {
  const char* kind;     // the lab-test kind (`soil_dem labtest KIND`)
  const char* name;     // the target's `property`
  const char* unit;     // "deg", "Pa", "1"
  double min, max;      // allowed target values, (min, max]
  // Positive and close to a power of a micro modulus (scale invariance, Obermayr & Dressler
  // n.d.): the first guess interpolates its logarithm.
  bool log_scale;
  const char* file;     // in the run's --out folder
  const char* column;   // the figure's column
  // Long tables (one property a row): the column whose cell selects the row, and that cell.
  const char* row_column;
  const char* row_key;
  Condition condition;
};

const std::vector<PropertySpec>& property_table();
const ConditionSpec& condition_spec(Condition c);

// nullptr when the kind has no such property.
const PropertySpec* find_property(const std::string& kind, const std::string& name);

// The kinds of the table, in table order (each once), and a kind's properties' names.
std::vector<std::string> calibration_kinds();
std::vector<std::string> property_names(const std::string& kind);

// The condition whose values split a kind's test into one run each (none: one run).
Condition split_condition(const std::string& kind);

// The values of a condition the scene's labtest section lists (empty for none).
std::vector<double> scene_condition_values(const labtest::LabtestConfig& lt, Condition c);

}  // namespace soil_dem::calibration
