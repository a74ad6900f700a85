#include "soil_dem/io/timeseries_writer.h"

#include "soil_dem/metrics/dig_metrics.h"

#include "append_file.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "soil_dem/sim/simulation.h"

namespace soil_dem::io {

using scene::SeriesQuantity;

namespace {

bool is_energy(SeriesQuantity q) {
  switch (q) {
    case SeriesQuantity::kinetic_energy:
    case SeriesQuantity::translational_kinetic_energy:
    case SeriesQuantity::rotational_kinetic_energy:
    case SeriesQuantity::gravitational_energy:
    case SeriesQuantity::elastic_energy:
    case SeriesQuantity::damping_dissipation:
    case SeriesQuantity::friction_dissipation:
    case SeriesQuantity::total_energy:
    case SeriesQuantity::energy_balance:
      return true;
    default:
      return false;
  }
}

bool is_contact(SeriesQuantity q) {
  return q == SeriesQuantity::contact_count || q == SeriesQuantity::wall_contact_count ||
         q == SeriesQuantity::coordination_number || q == SeriesQuantity::max_overlap_ratio;
}

void append_double(std::string& line, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  line += buf;
}

void append_long(std::string& line, long v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld", v);
  line += buf;
}

}  // namespace

std::vector<std::string> TimeSeriesWriter::column_names(const std::vector<SeriesQuantity>& quantities,
                                                        const Simulation& sim) {
  std::vector<std::string> names;
  for (const SeriesQuantity q : quantities) {
    switch (q) {
      case SeriesQuantity::time: names.push_back("time_s"); break;
      case SeriesQuantity::step: names.push_back("step"); break;
      case SeriesQuantity::kinetic_energy: names.push_back("kinetic_energy_J"); break;
      case SeriesQuantity::translational_kinetic_energy:
        names.push_back("translational_kinetic_energy_J");
        break;
      case SeriesQuantity::rotational_kinetic_energy: names.push_back("rotational_kinetic_energy_J"); break;
      case SeriesQuantity::gravitational_energy: names.push_back("gravitational_energy_J"); break;
      case SeriesQuantity::elastic_energy: names.push_back("elastic_energy_J"); break;
      case SeriesQuantity::damping_dissipation: names.push_back("damping_dissipation_J"); break;
      case SeriesQuantity::friction_dissipation: names.push_back("friction_dissipation_J"); break;
      case SeriesQuantity::total_energy: names.push_back("total_energy_J"); break;
      case SeriesQuantity::energy_balance: names.push_back("energy_balance_J"); break;
      case SeriesQuantity::contact_count: names.push_back("contact_count"); break;
      case SeriesQuantity::wall_contact_count: names.push_back("wall_contact_count"); break;
      case SeriesQuantity::coordination_number: names.push_back("coordination_number"); break;
      case SeriesQuantity::wall_forces:
        for (const Wall& w : sim.walls()) {
          names.push_back("wall." + w.name + ".fx_N");
          names.push_back("wall." + w.name + ".fy_N");
          names.push_back("wall." + w.name + ".fz_N");
        }
        break;
      case SeriesQuantity::max_overlap_ratio: names.push_back("max_overlap_ratio"); break;
      case SeriesQuantity::particle_count: names.push_back("particle_count"); break;
      case SeriesQuantity::broken_bonds: names.push_back("broken_bonds"); break;
      case SeriesQuantity::tool_forces:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"fx_N", "fy_N", "fz_N"}) names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_torques:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"tx_Nm", "ty_Nm", "tz_Nm"}) names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_forces_body:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"body_fx_N", "body_fy_N", "body_fz_N"})
            names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_work:
        for (const ToolBody& t : sim.tools()) names.push_back("tool." + t.name() + ".work_J");
        break;
      case SeriesQuantity::tool_torques_body:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"body_tx_Nm", "body_ty_Nm", "body_tz_Nm"})
            names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_wrench_mean:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"mean_fx_N", "mean_fy_N", "mean_fz_N", "mean_tx_Nm", "mean_ty_Nm", "mean_tz_Nm",
                                "mean_body_fx_N", "mean_body_fy_N", "mean_body_fz_N", "mean_body_tx_Nm",
                                "mean_body_ty_Nm", "mean_body_tz_Nm"})
            names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_pose:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"}) names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_energy_per_volume:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"energy_per_solid_volume_J_m3", "energy_per_bulk_volume_J_m3"})
            names.push_back("tool." + t.name() + "." + c);
        break;
      case SeriesQuantity::tool_fill:
        for (const ToolBody& t : sim.tools())
          for (const char* c : {"fill_count", "fill_mass_kg", "fill_solid_volume_m3", "fill_bulk_volume_m3",
                              "fill_ratio_struck", "fill_ratio_heaped"})
            names.push_back("tool." + t.name() + "." + c);
        break;
    }
  }
  return names;
}

TimeSeriesWriter::TimeSeriesWriter(const scene::TimeSeriesOutput& cfg, const std::string& path,
                                   const Simulation& sim)
    : quantities_(cfg.quantities),
      path_(path),
      wall_count_(sim.walls().size()),
      tool_count_(sim.tools().size()),
      means_(sim.tools().size()) {
  if (quantities_.empty()) throw Error(path_ + ": timeseries output has no quantities");
  for (const SeriesQuantity q : quantities_) {
    needs_energies_ = needs_energies_ || is_energy(q);
    needs_contacts_ = needs_contacts_ || is_contact(q);
  }
  columns_ = column_names(quantities_, sim);
  file_ = std::fopen(path_.c_str(), "w");
  if (!file_) throw Error(path_ + ": cannot create timeseries file: " + std::strerror(errno));
  std::string header;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) header += ',';
    header += columns_[c];
  }
  header += '\n';
  if (std::fputs(header.c_str(), file_) == EOF || std::fflush(file_) != 0) {
    const std::string why = std::strerror(errno);
    close();
    throw Error(path_ + ": cannot write timeseries header: " + why);
  }
}

TimeSeriesWriter::TimeSeriesWriter(const scene::TimeSeriesOutput& cfg, const std::string& path,
                                   const Simulation& sim, long long bytes, long rows)
    : quantities_(cfg.quantities),
      path_(path),
      wall_count_(sim.walls().size()),
      tool_count_(sim.tools().size()),
      rows_(rows),
      means_(sim.tools().size()) {
  for (const SeriesQuantity q : quantities_) {
    needs_energies_ = needs_energies_ || is_energy(q);
    needs_contacts_ = needs_contacts_ || is_contact(q);
  }
  columns_ = column_names(quantities_, sim);
  file_ = reopen_at(path_, bytes, "timeseries");
}

long long TimeSeriesWriter::bytes() const { return written_bytes(file_); }

TimeSeriesWriter::~TimeSeriesWriter() { close(); }

void TimeSeriesWriter::close() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

void TimeSeriesWriter::accumulate(const Simulation& sim, double dt) {
  for (std::size_t k = 0; k < means_.size() && k < sim.tools().size(); ++k) {
    const ToolBody& t = sim.tools()[k];
    means_[k].add(t.force_world, t.torque_world, t.state().T_world_body, dt);
  }
}

void TimeSeriesWriter::write(const Simulation& sim) {
  if (!file_) throw Error(path_ + ": timeseries file is closed");
  if (sim.walls().size() != wall_count_) {
    throw Error(path_ + ": the number of walls changed during the run (columns are fixed)");
  }
  if (sim.tools().size() != tool_count_) {
    throw Error(path_ + ": the number of tools changed during the run (columns are fixed)");
  }
  EnergyReport e;
  ContactStats c;
  if (needs_energies_) e = sim.energies();
  if (needs_contacts_) c = sim.contact_stats();

  // The fill is measured once per row even when two quantities use it.
  std::vector<tool::FillResult> fills(sim.tools().size());
  std::vector<char> have_fill(sim.tools().size(), 0);
  auto fill_of = [&](std::size_t k) -> const tool::FillResult& {
    if (!have_fill[k]) {
      fills[k] = sim.tool_fill(k);
      have_fill[k] = 1;
    }
    return fills[k];
  };
  std::string& line = line_;
  line.clear();
  bool first = true;
  auto sep = [&] {
    if (!first) line += ',';
    first = false;
  };
  for (const SeriesQuantity q : quantities_) {
    switch (q) {
      case SeriesQuantity::time: sep(); append_double(line, sim.time()); break;
      case SeriesQuantity::step: sep(); append_long(line, sim.step_count()); break;
      case SeriesQuantity::kinetic_energy: sep(); append_double(line, e.kinetic()); break;
      case SeriesQuantity::translational_kinetic_energy: sep(); append_double(line, e.kinetic_translational); break;
      case SeriesQuantity::rotational_kinetic_energy: sep(); append_double(line, e.kinetic_rotational); break;
      case SeriesQuantity::gravitational_energy: sep(); append_double(line, e.gravitational); break;
      case SeriesQuantity::elastic_energy: sep(); append_double(line, e.elastic); break;
      case SeriesQuantity::damping_dissipation: sep(); append_double(line, e.damping_dissipation); break;
      case SeriesQuantity::friction_dissipation: sep(); append_double(line, e.friction_dissipation); break;
      case SeriesQuantity::total_energy: sep(); append_double(line, e.total()); break;
      case SeriesQuantity::energy_balance: sep(); append_double(line, e.balance()); break;
      case SeriesQuantity::contact_count: sep(); append_long(line, c.contacts); break;
      case SeriesQuantity::wall_contact_count: sep(); append_long(line, c.wall_contacts); break;
      case SeriesQuantity::coordination_number: sep(); append_double(line, c.coordination); break;
      case SeriesQuantity::wall_forces:
        for (const Wall& w : sim.walls()) {
          for (int k = 0; k < 3; ++k) {
            sep();
            append_double(line, w.force[k]);
          }
        }
        break;
      case SeriesQuantity::max_overlap_ratio: sep(); append_double(line, c.max_overlap_ratio); break;
      case SeriesQuantity::broken_bonds: sep(); append_long(line, sim.bonds().broken); break;
      case SeriesQuantity::particle_count: {
        const ParticleState& s = sim.particles();
        long n = 0;
        for (std::size_t i = 0; i < s.size(); ++i) n += s.active(i) ? 1 : 0;
        sep();
        append_long(line, n);
        break;
      }
      case SeriesQuantity::tool_forces:
      case SeriesQuantity::tool_torques:
      case SeriesQuantity::tool_forces_body:
        for (const ToolBody& t : sim.tools()) {
          const Vec3 v = q == SeriesQuantity::tool_forces    ? t.force_world
                         : q == SeriesQuantity::tool_torques ? t.torque_world
                                                             : Vec3(t.state().T_world_body.linear().transpose() * t.force_world);
          for (int k = 0; k < 3; ++k) {
            sep();
            append_double(line, v[k]);
          }
        }
        break;
      case SeriesQuantity::tool_work:
        for (const ToolBody& t : sim.tools()) {
          sep();
          append_double(line, t.work);
        }
        break;
      case SeriesQuantity::tool_torques_body:
        for (const ToolBody& t : sim.tools()) {
          const Vec3 v = t.state().T_world_body.linear().transpose() * t.torque_world;
          for (int k = 0; k < 3; ++k) {
            sep();
            append_double(line, v[k]);
          }
        }
        break;
      case SeriesQuantity::tool_wrench_mean:
        for (const tool::WrenchAverager& a : means_)
          for (const Vec3& v : {a.mean_force_world(), a.mean_torque_world(), a.mean_force_body(), a.mean_torque_body()})
            for (int k = 0; k < 3; ++k) {
              sep();
              append_double(line, v[k]);
            }
        break;
      case SeriesQuantity::tool_pose:
        for (const ToolBody& t : sim.tools()) {
          const Eigen::Isometry3d& T = t.state().T_world_body;
          const Eigen::Quaterniond q(T.linear());
          for (const double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()}) {
            sep();
            append_double(line, v);
          }
        }
        break;
      case SeriesQuantity::tool_energy_per_volume:
        for (std::size_t k = 0; k < sim.tools().size(); ++k) {
          const tool::FillResult& f = fill_of(k);
          const double w = sim.tools()[k].work;
          for (const double vol : {f.solid_volume, f.bulk_volume}) {
            sep();
            append_double(line, metrics::energy_per_volume(w, vol));
          }
        }
        break;
      case SeriesQuantity::tool_fill:
        for (std::size_t k = 0; k < sim.tools().size(); ++k) {
          const tool::FillResult& f = fill_of(k);
          sep();
          append_long(line, f.count);
          sep();
          append_double(line, f.mass);
          for (const double v : {f.solid_volume, f.bulk_volume, f.ratio_struck, f.ratio_heaped}) {
            sep();
            append_double(line, v);
          }
        }
        break;
    }
  }
  line += '\n';
  if (std::fputs(line.c_str(), file_) == EOF || std::fflush(file_) != 0) {
    throw Error(path_ + ": cannot write timeseries row: " + std::strerror(errno));
  }
  ++rows_;
  for (auto& a : means_) a.reset();
}

}  // namespace soil_dem::io
