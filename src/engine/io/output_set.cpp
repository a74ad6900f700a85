#include "soil_dem/io/output_set.h"

#include <cmath>
#include <filesystem>
#include <system_error>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/hdf5_writer.h"
#include "soil_dem/io/ply_writer.h"
#include "soil_dem/io/surface_writer.h"
#include "soil_dem/io/timeseries_writer.h"
#include "soil_dem/io/tool_series_writer.h"
#include "soil_dem/io/trace_writer.h"

namespace soil_dem::io {

namespace fs = std::filesystem;

namespace {

void check_interval(double interval, const char* what) {
  if (!(interval > 0) || !std::isfinite(interval)) {
    throw Error(std::string("outputs.") + what + ".interval: value " + std::to_string(interval) +
                " is out of range (0, inf)");
  }
}

}  // namespace

OutputSet::OutputSet(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim) {
  const fs::path dir(out_dir.empty() ? "." : out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create output folder: " + ec.message());

  auto path_of = [&](const std::string& file, const char* what) {
    if (file.empty()) throw Error(std::string("outputs.") + what + ".file: empty file name");
    const std::string p = (dir / file).lexically_normal().string();
    for (const auto& other : files_) {
      if (other == p) throw Error(std::string("outputs.") + what + ".file: '" + p + "' is also written by another output");
    }
    // A file name with folders ("sub/traces.csv") gets its folder.
    const fs::path parent = fs::path(p).parent_path();
    if (!parent.empty()) {
      fs::create_directories(parent, ec);
      if (ec) throw Error(parent.string() + ": cannot create output folder: " + ec.message());
    }
    files_.push_back(p);
    return p;
  };

  if (cfg.timeseries) {
    check_interval(cfg.timeseries->interval, "timeseries");
    timeseries_ = std::make_unique<TimeSeriesWriter>(*cfg.timeseries, path_of(cfg.timeseries->file, "timeseries"), sim);
    timeseries_slot_.interval = cfg.timeseries->interval;
  }
  if (cfg.traces) {
    check_interval(cfg.traces->interval, "traces");
    traces_ = std::make_unique<TraceWriter>(*cfg.traces, path_of(cfg.traces->file, "traces"), sim);
    traces_slot_.interval = cfg.traces->interval;
  }
  if (cfg.frames) {
    check_interval(cfg.frames->interval, "frames");
    frames_ = std::make_unique<Hdf5FrameWriter>(*cfg.frames, path_of(cfg.frames->file, "frames"), sim);
    frames_slot_.interval = cfg.frames->interval;
  }
  if (frames_ && !sim.tools().empty()) {
    tool_series_slot_.interval = cfg.timeseries ? cfg.timeseries->interval : cfg.frames->interval;
    tool_series_ = std::make_unique<ToolSeriesWriter>(frames_->file_id(), frames_->path(), sim, tool_series_slot_.interval);
  }
  fed_step_ = sim.step_count();
  fed_time_ = sim.time();
  // The schedule starts at the simulation's current time (normally 0).
  const double t0 = sim.time();
  for (Slot* s : {&timeseries_slot_, &traces_slot_, &frames_slot_, &tool_series_slot_}) {
    if (s->interval > 0) s->next_k = static_cast<long>(std::ceil(t0 / s->interval - 0.5 * sim.dt() / s->interval - 1e-9));
    if (s->next_k < 0) s->next_k = 0;
  }
}

OutputSet::~OutputSet() = default;

template <class Writer>
void OutputSet::write_if_due(Writer& w, Slot& slot, const Simulation& sim) {
  const double half = 0.5 * sim.dt();
  const double t = sim.time();
  if (t < static_cast<double>(slot.next_k) * slot.interval - half) return;
  w.write(sim);
  slot.last_step = sim.step_count();
  // Next due time strictly after this one (several intervals may fit in one step).
  do {
    ++slot.next_k;
  } while (t >= static_cast<double>(slot.next_k) * slot.interval - half);
}

void OutputSet::on_step(const Simulation& sim) {
  if (finished_) return;
  if (sim.step_count() != fed_step_) {
    const double dt = sim.time() - fed_time_;
    if (timeseries_) timeseries_->accumulate(sim, dt);
    if (tool_series_) tool_series_->accumulate(sim, dt);
    fed_step_ = sim.step_count();
    fed_time_ = sim.time();
  }
  if (timeseries_) write_if_due(*timeseries_, timeseries_slot_, sim);
  if (tool_series_) write_if_due(*tool_series_, tool_series_slot_, sim);
  if (traces_) write_if_due(*traces_, traces_slot_, sim);
  if (frames_) write_if_due(*frames_, frames_slot_, sim);
}

void OutputSet::finish(const Simulation& sim) {
  if (finished_) return;
  finished_ = true;
  const long step = sim.step_count();
  if (timeseries_) {
    if (timeseries_slot_.last_step != step) timeseries_->write(sim);
    timeseries_->close();
  }
  if (traces_) {
    if (traces_slot_.last_step != step) traces_->write(sim);
    traces_->close();
  }
  if (tool_series_) {
    if (tool_series_slot_.last_step != step) tool_series_->write(sim);
    tool_series_->close();
  }
  if (frames_) {
    if (frames_slot_.last_step != step) frames_->write(sim);
    frames_->close();
    // Tool surface loads of the whole run: into the frames file and <tool>_surface.ply beside it.
    for (const ToolBody& tool : sim.tools()) {
      write_tool_surface_hdf5(frames_->path(), tool);
      const std::string ply = (fs::path(frames_->path()).parent_path() / (tool.name() + "_surface.ply")).string();
      write_tool_surface_ply(ply, tool);
      files_.push_back(ply);
    }
  }
}

std::vector<std::string> OutputSet::files() const { return files_; }

}  // namespace soil_dem::io
