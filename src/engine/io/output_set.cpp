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
  open(cfg, out_dir, sim, nullptr);
}

OutputSet::OutputSet(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim,
                     const ResumePoint& resume) {
  open(cfg, out_dir, sim, &resume);
}

void OutputSet::open(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim,
                     const ResumePoint* resume) {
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
  // A resumed run must have what the checkpoint says it had.
  const auto expect = [&](bool present, long long bytes_or_rows, const char* what) {
    if (resume && present != (bytes_or_rows >= 0))
      throw Error(std::string("outputs.") + what + ": the checkpoint was written " +
                  (present ? "without" : "with") + " this output; resume with the scene that wrote it");
  };

  if (cfg.timeseries) {
    check_interval(cfg.timeseries->interval, "timeseries");
    const std::string p = path_of(cfg.timeseries->file, "timeseries");
    expect(true, resume ? resume->timeseries_bytes : 0, "timeseries");
    timeseries_ = resume ? std::make_unique<TimeSeriesWriter>(*cfg.timeseries, p, sim, resume->timeseries_bytes,
                                                              resume->timeseries_rows)
                         : std::make_unique<TimeSeriesWriter>(*cfg.timeseries, p, sim);
    timeseries_slot_.interval = cfg.timeseries->interval;
  } else {
    expect(false, resume ? resume->timeseries_bytes : -1, "timeseries");
  }
  if (cfg.traces) {
    check_interval(cfg.traces->interval, "traces");
    const std::string p = path_of(cfg.traces->file, "traces");
    expect(true, resume ? resume->traces_bytes : 0, "traces");
    traces_ = resume ? std::make_unique<TraceWriter>(*cfg.traces, p, sim, resume->traces_bytes, resume->traces_rows)
                     : std::make_unique<TraceWriter>(*cfg.traces, p, sim);
    traces_slot_.interval = cfg.traces->interval;
  } else {
    expect(false, resume ? resume->traces_bytes : -1, "traces");
  }
  if (cfg.frames) {
    check_interval(cfg.frames->interval, "frames");
    const std::string p = path_of(cfg.frames->file, "frames");
    frames_ = resume ? std::make_unique<Hdf5FrameWriter>(*cfg.frames, p, sim, resume->frames)
                     : std::make_unique<Hdf5FrameWriter>(*cfg.frames, p, sim);
    frames_slot_.interval = cfg.frames->interval;
  }
  if (frames_ && !sim.tools().empty()) {
    tool_series_slot_.interval = cfg.timeseries ? cfg.timeseries->interval : cfg.frames->interval;
    tool_series_ = resume ? std::make_unique<ToolSeriesWriter>(frames_->file_id(), frames_->path(), sim,
                                                               resume->tool_series_rows)
                          : std::make_unique<ToolSeriesWriter>(frames_->file_id(), frames_->path(), sim,
                                                               tool_series_slot_.interval);
  }
  if (cfg.checkpoint) {
    check_interval(cfg.checkpoint->interval, "checkpoint");
    if (cfg.checkpoint->file.empty()) throw Error("outputs.checkpoint.file: empty file name");
    checkpoint_path_ = (dir / cfg.checkpoint->file).lexically_normal().string();
    for (const auto& other : files_)
      if (other == checkpoint_path_)
        throw Error("outputs.checkpoint.file: '" + checkpoint_path_ + "' is also written by another output");
    checkpoint_slot_.interval = cfg.checkpoint->interval;
  }
  if (resume) {
    const std::array<Slot*, 5> all = slots();
    for (std::size_t k = 0; k < all.size(); ++k) {
      all[k]->next_k = resume->next_k[k];
      all[k]->last_step = resume->last_step[k];
    }
    fed_step_ = resume->fed_step;
    fed_time_ = resume->fed_time;
    return;
  }
  fed_step_ = sim.step_count();
  fed_time_ = sim.time();
  // The schedule starts at the simulation's current time (normally 0).
  const double t0 = sim.time();
  for (Slot* s : slots()) {
    if (s->interval > 0) s->next_k = static_cast<long>(std::ceil(t0 / s->interval - 0.5 * sim.dt() / s->interval - 1e-9));
    if (s->next_k < 0) s->next_k = 0;
  }
  // The first checkpoint comes one interval in: the start is what the scene makes anyway.
  if (checkpoint_slot_.interval > 0 && checkpoint_slot_.next_k == 0) checkpoint_slot_.next_k = 1;
}

OutputSet::ResumePoint OutputSet::resume_point() const {
  ResumePoint r;
  if (timeseries_) {
    r.timeseries_bytes = timeseries_->bytes();
    r.timeseries_rows = timeseries_->rows();
  }
  if (traces_) {
    r.traces_bytes = traces_->bytes();
    r.traces_rows = traces_->rows();
  }
  if (frames_) r.frames = frames_->frames();
  if (tool_series_) r.tool_series_rows = tool_series_->rows();
  const std::array<const Slot*, 5> all{&timeseries_slot_, &traces_slot_, &frames_slot_, &tool_series_slot_,
                                       &checkpoint_slot_};
  for (std::size_t k = 0; k < all.size(); ++k) {
    r.next_k[k] = all[k]->next_k;
    r.last_step[k] = all[k]->last_step;
  }
  r.fed_step = fed_step_;
  r.fed_time = fed_time_;
  return r;
}

bool OutputSet::checkpoint_due(const Simulation& sim) const {
  if (finished_ || checkpoint_slot_.interval <= 0) return false;
  if (sim.time() < static_cast<double>(checkpoint_slot_.next_k) * checkpoint_slot_.interval - 0.5 * sim.dt())
    return false;
  const long step = sim.step_count();
  if (timeseries_ && timeseries_slot_.last_step != step) return false;
  if (tool_series_ && tool_series_slot_.last_step != step) return false;
  return true;
}

void OutputSet::checkpoint_written(const Simulation& sim) {
  const double half = 0.5 * sim.dt();
  checkpoint_slot_.last_step = sim.step_count();
  do {
    ++checkpoint_slot_.next_k;
  } while (sim.time() >= static_cast<double>(checkpoint_slot_.next_k) * checkpoint_slot_.interval - half);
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
