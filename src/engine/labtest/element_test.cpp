#include "soil_dem/labtest/element_test.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "soil_dem/labtest/contact_stress.h"
#include "element_cell.h"

namespace soil_dem::labtest {

namespace {

using detail::ElementCell;

double kinetic_ratio(const Simulation& sim) {
  const EnergyReport e = sim.energies();
  return e.elastic > 0 ? e.kinetic() / e.elastic : std::numeric_limits<double>::infinity();
}

// Steps until every servo face is within tolerance and the sample is quasi-static, checked every
// check_interval; returns false when `max_time` (s, of this call) runs out first.
bool hold_until_quiet(Simulation& sim, ElementCell& d, const ConsolidationConfig& c, double max_time,
                      ConsolidationReport& rep) {
  const long check = std::max(1L, std::lround(c.check_interval / sim.dt()));
  const double t0 = sim.time();
  for (;;) {
    for (long k = 0; k < check; ++k) {
      d.step();
      rep.peak_stress = rep.peak_stress.cwiseMax(d.reading().stress);
    }
    rep.steps += check;
    rep.max_error = d.largest_error();
    rep.kinetic_ratio = kinetic_ratio(sim);
    if (rep.max_error <= c.tolerance && rep.kinetic_ratio <= c.kinetic_ratio) return true;
    if (sim.time() - t0 >= max_time) return false;
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

ConsolidationReport consolidate_with(Simulation& sim, ElementCell& d, const LabtestConfig& cfg, double confining) {
  d.hold_isotropic(confining);
  ConsolidationReport rep;
  const ConsolidationConfig& c = cfg.consolidation;
  const double t0 = sim.time();
  bool done = false;
  {
    // Lowered friction packs the sample denser; the scene's own settings then hold it.
    PhaseOverrides o = sim.phase().overrides();
    if (c.friction) o.friction = *c.friction;
    if (c.global_damping) o.global_damping = *c.global_damping;
    ScopedPhase phase(sim, o);
    done = hold_until_quiet(sim, d, c, c.max_time, rep);
  }
  if (done && (c.friction || c.global_damping)) {
    // The restored friction re-evaluates with the next forces; hold until quiet under it.
    sim.particles_edited();
    done = hold_until_quiet(sim, d, c, c.max_time - (sim.time() - t0), rep);
  }
  rep.time = sim.time() - t0;
  rep.stress = d.reading().stress;
  rep.porosity = d.porosity();
  rep.contact_stress = contact_stress(sim, d.reading().volume).diagonal();
  if (!done)
    throw Error("labtest.consolidation.max_time: the sample did not consolidate to " + fmt(confining) +
                " Pa within " + fmt(c.max_time) + " s: largest face stress error " + fmt(rep.max_error) +
                " (tolerance " + fmt(c.tolerance) + "), kinetic/elastic energy " + fmt(rep.kinetic_ratio) +
                " (limit " + fmt(c.kinetic_ratio) +
                "); raise max_time or servo.max_speed, or add consolidation.global_damping");
  d.check_consolidated();
  return rep;
}

struct RowAccumulator {
  TestRow sum;
  long n = 0;
  void add(const TestRow& r) {
    sum.axial_strain += r.axial_strain;
    sum.volumetric_strain += r.volumetric_strain;
    sum.s1 += r.s1;
    sum.s2 += r.s2;
    sum.s3 += r.s3;
    sum.porosity += r.porosity;
    sum.time += r.time;
    ++n;
  }
  TestRow mean() const {
    TestRow m = sum;
    const double k = 1.0 / static_cast<double>(n);
    m.axial_strain *= k;
    m.volumetric_strain *= k;
    m.s1 *= k;
    m.s2 *= k;
    m.s3 *= k;
    m.porosity *= k;
    m.time *= k;
    return m;
  }
};

}  // namespace

double inertial_number(double strain_rate, double mean_diameter, double density, double pressure) {
  return strain_rate * mean_diameter * std::sqrt(density / pressure);
}

double initial_inertial_number(const Simulation& sim, const LabtestConfig& cfg) {
  // Only the grains are needed; the box's y extent is the plane-strain thickness, which the
  // mean diameter and density do not depend on.
  const GrainStats g = grain_stats(sim.particles(), sim.scene().simulation.plane_strain, 0);
  return inertial_number(cfg.axial_strain_rate, g.mean_diameter, g.density, cfg.confining_pressures.front());
}

ConsolidationReport consolidate(Simulation& sim, const LabtestConfig& cfg, double confining) {
  const auto d = detail::make_element_cell(sim, cfg);
  return consolidate_with(sim, *d, cfg, confining);
}

TestRun run_element_test(Simulation& sim, const LabtestConfig& cfg, double confining,
                         const std::function<void(const TestRow&)>& on_row) {
  const auto cell = detail::make_element_cell(sim, cfg);
  ElementCell& d = *cell;
  TestRun run;
  run.kind = cfg.kind;
  run.confining = confining;
  run.axial_strain_rate = cfg.axial_strain_rate;
  run.grains = d.grains();
  run.consolidation = consolidate_with(sim, d, cfg, confining);

  const bool biaxial = cfg.kind == LabtestKind::biaxial;
  const double h0 = d.reading().height, v0 = d.reading().volume;
  d.start_loading(confining, cfg.axial_strain_rate);
  const double t0 = sim.time();
  auto row_now = [&]() {
    const detail::CellReading c = d.reading();
    TestRow r;
    r.axial_strain = (h0 - c.height) / h0;
    r.volumetric_strain = (v0 - c.volume) / v0;
    r.s1 = c.stress.z();
    r.s2 = c.stress.y();
    r.s3 = biaxial ? c.stress.x() : 0.5 * (c.stress.x() + c.stress.y());
    r.porosity = d.porosity();
    r.time = sim.time() - t0;
    return r;
  };
  const bool discs = sim.scene().simulation.plane_strain;
  auto finish_row = [&](TestRow r) {
    if (!biaxial) r.s2 = r.s3;
    r.q = r.s1 - r.s3;
    // Plane-strain discs carry no out-of-plane stress (s2 = 0 on the untouched y faces): their
    // mean stress is the in-plane one.
    r.p = discs ? 0.5 * (r.s1 + r.s3) : (r.s1 + r.s2 + r.s3) / 3.0;
    r.inertial_number = r.p > 0 ? inertial_number(cfg.axial_strain_rate, run.grains.mean_diameter,
                                                 run.grains.density, r.p)
                                : std::numeric_limits<double>::infinity();
    run.rows.push_back(r);
    if (on_row) on_row(r);
  };
  finish_row(row_now());
  RowAccumulator acc;
  double next = cfg.record_strain_interval;
  const long max_steps = static_cast<long>(std::ceil(1.5 * cfg.max_axial_strain / (cfg.axial_strain_rate * sim.dt())));
  for (;;) {
    d.step();
    ++run.steps;
    const TestRow r = row_now();
    acc.add(r);
    if (r.axial_strain >= next - 1e-12 || r.axial_strain >= cfg.max_axial_strain) {
      finish_row(acc.mean());
      acc = RowAccumulator{};
      next += cfg.record_strain_interval;
    }
    if (r.axial_strain >= cfg.max_axial_strain) {
      run.final_face_stress = d.reading().stress;
      run.final_contact_stress = contact_stress(sim, d.reading().volume).diagonal();
      break;
    }
    if (run.steps > max_steps)
      throw Error("labtest: the axial strain reached only " + fmt(r.axial_strain) + " after " +
                  std::to_string(run.steps) + " steps (the end faces are driven at the axial strain rate)");
  }
  return run;
}

}  // namespace soil_dem::labtest
