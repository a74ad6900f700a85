// The property table of `soil_dem calibrate` and the figures read from the lab tests' files: the
// mean over pressures or the row at one, a damping ratio interpolated in log(gamma) between two
// measured amplitudes, keyed rows (the oedometer's long table, the direct shear envelopes), and
// the refusals (missing file or column, a NaN cell).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_folders.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/calibration/figures.h"
#include "soil_dem/calibration/properties.h"
#include "soil_dem/core/types.h"

namespace soil_dem {
namespace {

namespace cal = calibration;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string folder(const std::string& name) {
  return test::fresh_test_folder("calibration_properties/" + name).string();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

double figure(const std::string& kind, const std::string& name, std::optional<double> at,
              const std::vector<std::string>& dirs) {
  const cal::PropertySpec* p = cal::find_property(kind, name);
  if (!p) throw Error("no property " + kind + " " + name);
  return cal::figure_at(*p, at, cal::property_rows(*p, dirs));
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CalibrationProperties, TableNamesEveryKindsFileAndTheReposeAngle) {
  const auto kinds = cal::calibration_kinds();
  for (const char* k : {"triaxial", "biaxial", "direct_shear", "oedometer", "torsional_shear", "repose"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), k), kinds.end()) << k;
  const cal::PropertySpec* r = cal::find_property("repose", "repose_angle_deg");
  ASSERT_NE(r, nullptr);
  EXPECT_STREQ(r->file, "repose_properties.csv");
  EXPECT_STREQ(r->column, "repose_angle_deg");
  EXPECT_EQ(cal::find_property("oedometer", "phi_peak_deg"), nullptr);
  // Only the element tests are split over their confining pressures.
  EXPECT_EQ(cal::split_condition("triaxial"), cal::Condition::confining_pressure);
  EXPECT_EQ(cal::split_condition("torsional_shear"), cal::Condition::none);
  EXPECT_EQ(cal::split_condition("repose"), cal::Condition::none);
  for (const cal::PropertySpec& p : cal::property_table()) {
    EXPECT_LT(p.min, p.max) << p.kind << " " << p.name;
    EXPECT_TRUE(!p.log_scale || p.min >= 0) << p.kind << " " << p.name;  // a logarithm needs a positive figure
    EXPECT_EQ(cal::find_property(p.kind, p.name), &p) << "duplicate " << p.kind << " " << p.name;
  }
}

TEST(CalibrationProperties, ElementTestFigureIsTheRowAtThePressureOrTheMean) {
  const std::string a = folder("tx50"), b = folder("tx100");
  const std::string head = "sigma3_Pa,q_peak_Pa,phi_peak_deg,phi_residual_deg,e50_Pa,psi_deg\n";
  write(a + "/triaxial_properties.csv", head + "50000,120000,36.0,30.0,2e7,10\n");
  write(b + "/triaxial_properties.csv", head + "100000,230000,34.0,29.0,3e7,8\n");
  EXPECT_DOUBLE_EQ(figure("triaxial", "phi_peak_deg", 1e5, {a, b}), 34.0);
  EXPECT_DOUBLE_EQ(figure("triaxial", "phi_peak_deg", std::nullopt, {a, b}), 35.0);
  EXPECT_DOUBLE_EQ(figure("triaxial", "e50_Pa", 5e4, {a, b}), 2e7);
  EXPECT_THAT(error_of([&] { figure("triaxial", "phi_peak_deg", 2e5, {a, b}); }), HasSubstr("no figure at 200000 Pa"));
}

TEST(CalibrationProperties, DampingRatioIsInterpolatedInLogStrainBetweenMeasuredAmplitudes) {
  const std::string d = folder("tor");
  write(d + "/torsional_shear_properties.csv",
        "target_shear_strain,shear_strain_amplitude,shear_stress_amplitude_Pa,shear_modulus_Pa,damping_ratio\n"
        "0.0001,0.0001,1100,1.1e7,0.01\n"
        "0.001,0.001,7000,7e6,0.09\n"
        "0.01,0.01,30000,3e6,0.25\n");
  // At a measured amplitude: its own figure.
  EXPECT_DOUBLE_EQ(figure("torsional_shear", "damping_ratio", 1e-3, {d}), 0.09);
  // sqrt(1e-4 * 1e-3) is half way between them in log(gamma): the mean of the two figures.
  EXPECT_NEAR(figure("torsional_shear", "damping_ratio", std::sqrt(1e-7), {d}), 0.05, 1e-12);
  // 3e-3 is log10(3) = 0.477 of the decade 1e-3..1e-2.
  EXPECT_NEAR(figure("torsional_shear", "shear_modulus_Pa", 3e-3, {d}), 7e6 + std::log10(3.0) * (3e6 - 7e6), 1e-3);
  // Beyond the measured span: the nearest amplitude's figure, never an extrapolation.
  EXPECT_DOUBLE_EQ(figure("torsional_shear", "damping_ratio", 0.02, {d}), 0.25);
}

TEST(CalibrationProperties, KeyedRowsOfTheOedometerAndTheDirectShearEnvelope) {
  const std::string o = folder("oed"), s = folder("ds");
  write(o + "/oedometer_properties.csv",
        "property,value,units\npeak_stress,9.5e5,Pa\nsecant_modulus,4.2e7,Pa\nunloading_modulus,1.8e8,Pa\n");
  write(s + "/direct_shear_envelope.csv",
        "envelope,phi_rad,phi_deg,cohesion_Pa,has_cohesion\npeak,0.6,34.4,100,1\nresidual,0.5,28.6,0,1\n");
  EXPECT_DOUBLE_EQ(figure("oedometer", "constrained_modulus_Pa", std::nullopt, {o}), 4.2e7);
  EXPECT_DOUBLE_EQ(figure("oedometer", "unloading_modulus_Pa", std::nullopt, {o}), 1.8e8);
  EXPECT_DOUBLE_EQ(figure("direct_shear", "phi_peak_deg", std::nullopt, {s}), 34.4);
  EXPECT_DOUBLE_EQ(figure("direct_shear", "phi_residual_deg", std::nullopt, {s}), 28.6);
}

TEST(CalibrationProperties, MissingFilesColumnsAndNaNAreRefused) {
  const std::string d = folder("bad");
  EXPECT_THAT(error_of([&] { figure("repose", "repose_angle_deg", std::nullopt, {d}); }),
              HasSubstr("repose_properties.csv: missing (the run wrote no properties)"));
  write(d + "/repose_properties.csv", "angle_deg\n31\n");
  EXPECT_THAT(error_of([&] { figure("repose", "repose_angle_deg", std::nullopt, {d}); }),
              HasSubstr("repose_properties.csv: no column 'repose_angle_deg'"));
  write(d + "/repose_properties.csv", "repose_angle_deg,height_m\nnan,0.01\n");
  EXPECT_THAT(error_of([&] { figure("repose", "repose_angle_deg", std::nullopt, {d}); }),
              HasSubstr("column 'repose_angle_deg': nan is not a finite figure"));
  write(d + "/repose_properties.csv", "repose_angle_deg,height_m\n31.5,0.01\n");
  EXPECT_DOUBLE_EQ(figure("repose", "repose_angle_deg", std::nullopt, {d}), 31.5);
  write(d + "/oedometer_properties.csv", "property,value,units\npeak_stress,9.5e5,Pa\n");
  EXPECT_THAT(error_of([&] { figure("oedometer", "constrained_modulus_Pa", std::nullopt, {d}); }),
              HasSubstr("no row with property = secant_modulus"));
}

}  // namespace
}  // namespace soil_dem
