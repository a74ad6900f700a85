#include "soil_dem/calibration/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::calibration {

namespace {

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::size_t column_index(const CsvTable& t, const std::string& name, const std::string& path) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  if (it == t.header.end()) throw Error(path + ": no column '" + name + "'");
  return static_cast<std::size_t>(it - t.header.begin());
}

double number(const std::string& cell, const std::string& path, const std::string& column) {
  double v = 0;
  try {
    std::size_t used = 0;
    v = std::stod(cell, &used);
    if (used != cell.size()) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw Error(path + ": column '" + column + "': '" + cell + "' is not a number");
  }
  // stod reads "nan" and "inf": a run that wrote one has no figure.
  if (!std::isfinite(v)) throw Error(path + ": column '" + column + "': " + cell + " is not a finite figure");
  return v;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

CsvTable read_csv_table(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(path + ": missing (the run wrote no properties)");
  CsvTable t;
  std::string line;
  if (!std::getline(f, line)) throw Error(path + ": empty");
  t.header = split_line(line);
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    t.rows.push_back(split_line(line));
    if (t.rows.back().size() != t.header.size())
      throw Error(path + ": line " + std::to_string(t.rows.size() + 1) + " has " + std::to_string(t.rows.back().size()) +
                  " cells, the header " + std::to_string(t.header.size()));
  }
  return t;
}

std::vector<std::pair<double, double>> property_rows(const PropertySpec& p, const std::vector<std::string>& run_dirs) {
  const ConditionSpec& cond = condition_spec(p.condition);
  std::vector<std::pair<double, double>> out;
  for (const std::string& dir : run_dirs) {
    const std::string path = dir + "/" + p.file;
    const CsvTable t = read_csv_table(path);
    const std::size_t col = column_index(t, p.column, path);
    const bool keyed = *p.row_column != '\0';
    const std::size_t key_col = keyed ? column_index(t, p.row_column, path) : 0;
    const bool has_cond = p.condition != Condition::none;
    const std::size_t cond_col = has_cond ? column_index(t, cond.column, path) : 0;
    std::size_t found = 0;
    for (const auto& row : t.rows) {
      if (keyed && row[key_col] != p.row_key) continue;
      out.emplace_back(has_cond ? number(row[cond_col], path, cond.column) : 0.0, number(row[col], path, p.column));
      ++found;
    }
    if (found == 0)
      throw Error(path + (keyed ? ": no row with " + std::string(p.row_column) + " = " + p.row_key : ": no rows"));
  }
  return out;
}

double figure_at(const PropertySpec& p, const std::optional<double>& at, std::vector<std::pair<double, double>> rows) {
  if (rows.empty()) throw Error(std::string(p.kind) + " " + p.name + ": no figures");
  if (!at || p.condition == Condition::none) {
    double s = 0;
    for (const auto& r : rows) s += r.second;
    return s / static_cast<double>(rows.size());
  }
  if (p.condition == Condition::confining_pressure) {
    double s = 0;
    int n = 0;
    for (const auto& r : rows)
      if (std::abs(r.first - *at) <= 1e-9 * std::abs(*at)) {
        s += r.second;
        ++n;
      }
    if (n == 0) throw Error(std::string(p.kind) + " " + p.name + ": no figure at " + fmt(*at) + " " + condition_spec(p.condition).unit);
    return s / n;
  }
  // Strain amplitude: G and D curves are smooth in log(gamma) (Kramer 1996, ch. 6), so the
  // interpolation is linear in log(gamma). The measured amplitudes differ from the scene's by a
  // fraction of a percent, so a target at the scene's first or last amplitude may fall just
  // outside their span: then the nearest figure stands.
  std::sort(rows.begin(), rows.end());
  if (*at <= rows.front().first) return rows.front().second;
  if (*at >= rows.back().first) return rows.back().second;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (*at > rows[k].first) continue;
    const double g0 = rows[k - 1].first, g1 = rows[k].first;
    if (!(g0 > 0) || g1 == g0) return rows[k].second;
    const double w = std::log(*at / g0) / std::log(g1 / g0);
    return rows[k - 1].second + w * (rows[k].second - rows[k - 1].second);
  }
  return rows.back().second;
}

}  // namespace soil_dem::calibration
