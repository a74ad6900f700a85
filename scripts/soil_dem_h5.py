#!/usr/bin/env python3
"""Reads the HDF5 files of a soil_dem run: the frames file of `soil_dem run` (outputs.frames) and
the log of soil_dem_node (~log_file), which share one layout (include/soil_dem/io/hdf5_writer.h,
io/tool_series_writer.h, io/surface_writer.h); the node's log adds its joint states, resets and
/log attributes (include/soil_dem/session/dig_log.h).

As a module:
    import soil_dem_h5
    run = soil_dem_h5.open("out/demo-cli/frames.h5")   # or out/demo/dig.h5
    run.kind                         # "frames" (soil_dem run) or "node log" (soil_dem_node)
    run.attrs["dt_s"]                # root attributes (scene, materials, time step, ...)
    run.frame_count, run.frame_times
    run.frame(10)["position"]        # particles of frame 10 (dict of arrays, "time_s", "step")
    run.tools                        # tool names, e.g. ["bucket"]
    s = run.tool_series("bucket")    # dict of numpy arrays: time, position, orientation,
    s["mean_force"], s.units["mean_force"]   # force, mean_force_body, torque, ..., work, fill_*
    run.surface("bucket")            # per-triangle loads and wear, or None
    run.joint_series()               # node log: time, position, velocity, effort; None otherwise
    run.joint_names, run.resets      # node log: joint names, session times of ~reset
    run.log_attrs["param:wrench_rate"]   # node log: /log attributes (strings); {} otherwise

As a command, prints what a file holds:
    /usr/bin/python3 scripts/soil_dem_h5.py FILE.h5

Needs h5py and numpy (Debian: python3-h5py python3-numpy, installed by scripts/setup.sh).
"""
import sys

import h5py
import numpy as np

FRAMES_FORMAT = "soil_dem frames 1"
NODE_LOG_FORMAT = "soil_dem node log 1"


class Table(dict):
    """Datasets of one group as numpy arrays, with their `units` and the group's attributes."""

    def __init__(self, group):
        super().__init__((name, np.array(d)) for name, d in group.items() if isinstance(d, h5py.Dataset))
        self.units = {name: text(d.attrs["units"]) for name, d in group.items()
                      if isinstance(d, h5py.Dataset) and "units" in d.attrs}
        self.attrs = {k: value(v) for k, v in group.attrs.items()}


class RunFile:
    def __init__(self, path):
        self.path = path
        with h5py.File(path, "r") as f:
            self.attrs = {k: value(v) for k, v in f.attrs.items()}
            if self.attrs.get("format") != FRAMES_FORMAT:
                raise KeyError("format %r is not %r (a soil_dem frames file or node log)"
                               % (self.attrs.get("format"), FRAMES_FORMAT))
            self.log_attrs = {k: text(v) for k, v in f["log"].attrs.items()} if "log" in f else {}
            self.kind = "node log" if "log" in f else "frames"
            frames = f["frames"]
            self.frame_count = int(frames.attrs["frame_count"])
            self.frame_times = np.array([float(frames["%06d" % k].attrs["time_s"]) for k in range(self.frame_count)])
            self.tools = sorted(f["tools"].keys()) if "tools" in f else []
            self.joint_names = []
            self.resets = np.zeros(0)
            if "series/joint_states" in f:
                self.joint_names = text(f["series/joint_states"].attrs["joint_names"]).split(",")
            if "series/resets/time" in f:
                self.resets = np.array(f["series/resets/time"])

    def frame(self, k):
        """Frame k: its datasets (active particles, wall forces; contacts/ as "contacts/<name>"),
        with "time_s" and "step"."""
        if not 0 <= k < self.frame_count:
            raise IndexError("%s: frame %d of %d" % (self.path, k, self.frame_count))
        with h5py.File(self.path, "r") as f:
            g = f["frames/%06d" % k]
            out = {}
            g.visititems(lambda name, d: out.__setitem__(name, np.array(d)) if isinstance(d, h5py.Dataset) else None)
            out["time_s"] = float(g.attrs["time_s"])
            out["step"] = int(g.attrs["step"])
            return out

    def _tool(self, name):
        if not self.tools and self.kind == "node log" and self.log_attrs.get("format") != NODE_LOG_FORMAT:
            # Its frames and /log read as before; its bucket series was /series/bucket.
            raise KeyError("%s: a node log written before %r (no /tools): its series are not read"
                           % (self.path, NODE_LOG_FORMAT))
        if name is None:
            if len(self.tools) != 1:
                raise KeyError("%s: %d tools (%s): name one" % (self.path, len(self.tools), ", ".join(self.tools)))
            return self.tools[0]
        if name not in self.tools:
            raise KeyError("%s: no tool %r (tools: %s)" % (self.path, name, ", ".join(self.tools) or "none"))
        return name

    def tool_series(self, name=None):
        """The tool's series (/tools/<name>/series; the only tool when name is None)."""
        name = self._tool(name)
        with h5py.File(self.path, "r") as f:
            if "tools/%s/series" % name not in f:
                raise KeyError("%s: tool %r has no series" % (self.path, name))
            return Table(f["tools/%s/series" % name])

    def surface(self, name=None):
        """The tool's per-triangle surface loads (/tools/<name>/surface), None when not written."""
        name = self._tool(name)
        with h5py.File(self.path, "r") as f:
            g = f.get("tools/%s/surface" % name)
            return Table(g) if g is not None else None

    def joint_series(self):
        """The node log's joint states (time, position, velocity, effort), None in a frames file."""
        with h5py.File(self.path, "r") as f:
            g = f.get("series/joint_states")
            return Table(g) if g is not None else None


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def value(v):
    """An attribute as Python: str for strings, lists of str for string arrays, numbers as read."""
    if isinstance(v, (bytes, str)):
        return text(v)
    if isinstance(v, np.ndarray) and v.dtype.kind in "OSU":
        return [text(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def open(path):  # noqa: A001 (the reader's one entry point, as h5py.File or builtins.open)
    return RunFile(path)


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        run = open(argv[1])
        print("%s: %s of scene %r, %d frames" % (run.path, run.kind, run.attrs.get("scene_name", ""), run.frame_count))
        for tool in run.tools:
            s = run.tool_series(tool)
            print("  tool %s: %d rows (%s)" % (tool, len(s.get("time", [])), ", ".join(sorted(s))))
            print("  tool %s: surface %s" % (tool, "written" if run.surface(tool) is not None else "not written"))
        joints = run.joint_series()
        if joints is not None:
            print("  joints %s: %d rows; %d resets"
                  % (", ".join(run.joint_names), len(joints["time"]), len(run.resets)))
    except (OSError, KeyError) as e:
        print("soil_dem_h5: %s: %s" % (argv[1], e), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
