// The writers a scene's `outputs:` section asks for, driven on a common schedule.
//
// Schedule: an output with interval I writes when time >= k I - dt/2 for its next k (k = 0, 1,
// ...; no drift accumulation), so call on_step once before the first step (the time-0 write)
// and after every step; finish() writes the end state of every output that was not written at
// the current step, and closes the files. Every file is flushed after every write, so a run
// stopped by an exception from Simulation::step leaves valid files behind.
//
// With frames and tools, the frames file also gets each tool's series (/tools/<name>/series, see
// io/tool_series_writer.h), on the timeseries interval when there is a timeseries, else on the
// frames interval. Mean wrenches (timeseries `tool_wrench_mean`, the series' mean_*) average the
// steps between two rows: on_step feeds each step's wrench with dt = the time since the previous
// on_step, so call it after every step.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

class TimeSeriesWriter;
class TraceWriter;
class Hdf5FrameWriter;
class ToolSeriesWriter;

class OutputSet {
 public:
  // Creates out_dir (and parents) and opens every configured output; relative file names are
  // taken relative to out_dir. Throws soil_dem::Error on an invalid interval, two outputs with
  // the same file, an unknown traced id or a file that cannot be created.
  OutputSet(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim);

  // Where every file stood when a checkpoint was written (io/checkpoint.h), and the schedule.
  struct ResumePoint {
    long long timeseries_bytes = -1, traces_bytes = -1;  // -1: no such output
    long timeseries_rows = 0, traces_rows = 0, frames = 0, tool_series_rows = 0;
    std::array<long, 5> next_k{};     // timeseries, traces, frames, tool series, checkpoint
    std::array<long, 5> last_step{};  // the same order
    long fed_step = 0;
    double fed_time = 0;  // s
  };
  // Resumes: reopens the files of `cfg` in out_dir as they stood at `resume`, cutting what was
  // written after it. Throws soil_dem::Error naming a file that is missing or shorter.
  OutputSet(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim,
            const ResumePoint& resume);
  ~OutputSet();
  ResumePoint resume_point() const;

  // outputs.checkpoint: due at its interval, at the first step after it where every writer that
  // averages over steps (timeseries, tool series) has just written its row, so that a resumed run
  // loses no partial mean. checkpoint_written() moves the schedule on.
  bool checkpoint_due(const Simulation& sim) const;
  void checkpoint_written(const Simulation& sim);
  const std::string& checkpoint_path() const { return checkpoint_path_; }  // "" without one
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Writes every output that is due at sim.time(). No-op after finish().
  void on_step(const Simulation& sim);
  // Final write of each output at the current (end) time unless it was written at this step;
  // then closes the files. Idempotent.
  void finish(const Simulation& sim);

  // Paths of the files this set writes (timeseries, traces, frames, in that order, if present);
  // after finish(), with tools and frames, also each tool's <tool>_surface.ply (the surface loads
  // also go into the frames file, /tools/<tool>/surface: see io/surface_writer.h).
  std::vector<std::string> files() const;
  bool finished() const { return finished_; }

 private:
  struct Slot {
    double interval = 0;   // s
    long next_k = 0;       // next due time is next_k * interval
    long last_step = -1;   // step of the last write
  };
  template <class Writer>
  void write_if_due(Writer& w, Slot& slot, const Simulation& sim);
  void open(const scene::OutputConfig& cfg, const std::string& out_dir, const Simulation& sim,
            const ResumePoint* resume);
  std::array<Slot*, 5> slots() { return {&timeseries_slot_, &traces_slot_, &frames_slot_, &tool_series_slot_, &checkpoint_slot_}; }

  std::unique_ptr<TimeSeriesWriter> timeseries_;
  std::unique_ptr<TraceWriter> traces_;
  std::unique_ptr<Hdf5FrameWriter> frames_;
  std::unique_ptr<ToolSeriesWriter> tool_series_;  // after frames_: closed before its file
  Slot timeseries_slot_, traces_slot_, frames_slot_, tool_series_slot_, checkpoint_slot_;
  std::string checkpoint_path_;
  long fed_step_ = 0;    // step of the last wrench fed to the means
  double fed_time_ = 0;  // s, its time
  std::vector<std::string> files_;
  bool finished_ = false;
};

}  // namespace soil_dem::io
