// The property table of `soil_dem calibrate` (docs/calibration.md, "Properties"). Columns are
// those the lab tests write (docs/lab-tests.md, each test's outputs).
#include "soil_dem/calibration/properties.h"

#include <algorithm>
#include <limits>

namespace soil_dem::calibration {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Condition kNone = Condition::none;
constexpr Condition kSigma3 = Condition::confining_pressure;
constexpr Condition kGamma = Condition::shear_strain_amplitude;

// kind, property, unit, (min, max], log_scale, file, column, row column, row key, condition.
// A friction angle is in (0, 90] deg for a cohesionless material, the dilatancy angle may be
// negative (contraction), a modulus or strength is positive; D = W_D / (4 pi W_S) of a closed
// loop is below 1 / pi for any loop inside its secant's box, so (0, 1] bounds it generously.
const std::vector<PropertySpec> kTable = {
    {"triaxial", "phi_peak_deg", "deg", 0, 90, false, "triaxial_properties.csv", "phi_peak_deg", "", "", kSigma3},
    {"triaxial", "phi_residual_deg", "deg", 0, 90, false, "triaxial_properties.csv", "phi_residual_deg", "", "", kSigma3},
    {"triaxial", "e50_Pa", "Pa", 0, kInf, true, "triaxial_properties.csv", "e50_Pa", "", "", kSigma3},
    {"triaxial", "q_peak_Pa", "Pa", 0, kInf, true, "triaxial_properties.csv", "q_peak_Pa", "", "", kSigma3},
    {"triaxial", "psi_deg", "deg", -90, 90, false, "triaxial_properties.csv", "psi_deg", "", "", kSigma3},
    {"biaxial", "phi_peak_deg", "deg", 0, 90, false, "biaxial_properties.csv", "phi_peak_deg", "", "", kSigma3},
    {"biaxial", "phi_residual_deg", "deg", 0, 90, false, "biaxial_properties.csv", "phi_residual_deg", "", "", kSigma3},
    {"biaxial", "e50_Pa", "Pa", 0, kInf, true, "biaxial_properties.csv", "e50_Pa", "", "", kSigma3},
    {"biaxial", "q_peak_Pa", "Pa", 0, kInf, true, "biaxial_properties.csv", "q_peak_Pa", "", "", kSigma3},
    {"biaxial", "psi_deg", "deg", -90, 90, false, "biaxial_properties.csv", "psi_deg", "", "", kSigma3},
    {"direct_shear", "phi_peak_deg", "deg", 0, 90, false, "direct_shear_envelope.csv", "phi_deg", "envelope", "peak", kNone},
    {"direct_shear", "phi_residual_deg", "deg", 0, 90, false, "direct_shear_envelope.csv", "phi_deg", "envelope", "residual", kNone},
    {"oedometer", "constrained_modulus_Pa", "Pa", 0, kInf, true, "oedometer_properties.csv", "value", "property", "secant_modulus", kNone},
    {"oedometer", "unloading_modulus_Pa", "Pa", 0, kInf, true, "oedometer_properties.csv", "value", "property", "unloading_modulus", kNone},
    {"torsional_shear", "shear_modulus_Pa", "Pa", 0, kInf, true, "torsional_shear_properties.csv", "shear_modulus_Pa", "", "", kGamma},
    {"torsional_shear", "damping_ratio", "1", 0, 1, false, "torsional_shear_properties.csv", "damping_ratio", "", "", kGamma},
    {"repose", "repose_angle_deg", "deg", 0, 90, false, "repose_properties.csv", "repose_angle_deg", "", "", kNone},
};

// condition, target key, unit, file column, scene key, split, required.
const ConditionSpec kConditions[] = {
    {Condition::none, "", "", "", "", false, false},
    {Condition::confining_pressure, "confining_pressure", "Pa", "sigma3_Pa", "labtest.confining_pressures", true, false},
    {Condition::shear_strain_amplitude, "shear_strain_amplitude", "1", "shear_strain_amplitude",
     "labtest.shear_strain_amplitudes", false, true},
};

}  // namespace

const std::vector<PropertySpec>& property_table() { return kTable; }

const ConditionSpec& condition_spec(Condition c) {
  for (const ConditionSpec& s : kConditions)
    if (s.condition == c) return s;
  return kConditions[0];
}

const PropertySpec* find_property(const std::string& kind, const std::string& name) {
  for (const PropertySpec& p : kTable)
    if (kind == p.kind && name == p.name) return &p;
  return nullptr;
}

std::vector<std::string> calibration_kinds() {
  std::vector<std::string> out;
  for (const PropertySpec& p : kTable)
    if (std::find(out.begin(), out.end(), p.kind) == out.end()) out.push_back(p.kind);
  return out;
}

std::vector<std::string> property_names(const std::string& kind) {
  std::vector<std::string> out;
  for (const PropertySpec& p : kTable)
    if (kind == p.kind) out.push_back(p.name);
  return out;
}

Condition split_condition(const std::string& kind) {
  for (const PropertySpec& p : kTable)
    if (kind == p.kind && condition_spec(p.condition).split) return p.condition;
  return Condition::none;
}

std::vector<double> scene_condition_values(const labtest::LabtestConfig& lt, Condition c) {
  switch (c) {
    case Condition::confining_pressure: return lt.confining_pressures;
    case Condition::shear_strain_amplitude: return lt.torsional.shear_strain_amplitudes;
    case Condition::none: break;
  }
  return {};
}

}  // namespace soil_dem::calibration
