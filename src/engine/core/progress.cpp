#include "soil_dem/core/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace soil_dem {

std::string format_progress(const PhaseProgress& p, double wall) {
  char buf[160];
  std::string out = p.phase + ": t = ";
  std::snprintf(buf, sizeof buf, p.max_time > 0 ? "%.4g/%.4g s (max_time)" : "%.4g s", p.simulated, p.max_time);
  out += buf;
  if (p.stage > 0) out += ", stage " + std::to_string(p.stage);
  if (std::isfinite(p.kinetic_energy)) {
    std::snprintf(buf, sizeof buf, ", KE %.3g J/particle", p.kinetic_energy);
    out += buf;
    if (std::isfinite(p.kinetic_threshold)) {
      std::snprintf(buf, sizeof buf, " (ends below %.3g)", p.kinetic_threshold);
      out += buf;
    }
  } else if (std::isfinite(p.kinetic_threshold)) {
    std::snprintf(buf, sizeof buf, ", ends when KE < %.3g J/particle", p.kinetic_threshold);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, ", wall %.1f s", wall);
  out += buf;
  if (p.max_time > 0 && p.simulated > 0) {
    std::snprintf(buf, sizeof buf, ", ETA <= %.0f s", wall * std::max(0.0, p.max_time - p.simulated) / p.simulated);
    out += buf;
  }
  return out;
}

}  // namespace soil_dem
