// A target's figure from the files of a test's runs (the PropertySpec says which file, row and
// column): the mean over the rows, the row at a named confining pressure, or the figure at a
// named strain amplitude interpolated between the measured ones (docs/calibration.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soil_dem/calibration/properties.h"

namespace soil_dem::calibration {

// A CSV file with a header line, its cells as text.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
// Throws soil_dem::Error naming the file when it is missing or a row's width is not the header's.
CsvTable read_csv_table(const std::string& path);

// (condition, figure) of every row that holds the property, over the runs' folders in order.
// Throws Error (file, column) when a file, column or row is missing or a cell is not a finite
// number.
std::vector<std::pair<double, double>> property_rows(const PropertySpec& p, const std::vector<std::string>& run_dirs);

// The figure at `at` (the target's condition value; none: the mean over the rows). Confining
// pressure: the rows at that pressure (relative 1e-9). Strain amplitude: linear in log(gamma)
// between the two measured amplitudes around it; outside their span, the nearest one's figure.
// Throws Error when no row matches.
double figure_at(const PropertySpec& p, const std::optional<double>& at, std::vector<std::pair<double, double>> rows);

}  // namespace soil_dem::calibration
