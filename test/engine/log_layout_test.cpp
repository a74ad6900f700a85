// The ROS node's HDF5 log (session/dig_log.h) and `soil_dem run`'s frames file (io/output_set.h)
// share one layout: every object of the CLI's file is in the node's log with the same path,
// dataset names, column count, type and units (and the same other dataset attributes), and the
// node adds only its documented groups. One Python reader (scripts/soil_dem_h5.py) reads both:
// test/scripts/soil_dem_h5_check.py runs it and the scripts built on it on the two files.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "soil_dem/io/output_set.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/session/dig_log.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_setup.h"

#ifndef SOIL_DEM_SOURCE_DIR
#error "SOIL_DEM_SOURCE_DIR must be defined by the build"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;

// The small dig in a narrow bin of 500 spheres with a short deposition: a layout test, not a dig.
scene::SceneConfig tiny_dig() {
  return scene::load_scene_file(std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/small_dig.yaml",
                                {"particles.0.random.count=500",
                                 "particles.0.random.region.box.min=[5.0,-0.3,-0.12]",
                                 "particles.0.random.region.box.max=[6.2,0.3,0.2]",
                                 "walls.0.box.min=[5.0,-0.3,-0.12]", "walls.0.box.max=[6.2,0.3,0.5]",
                                 "deposition.max_time=0.02", "simulation.threads=1"});
}

// What describes an HDF5 object for the layout: its kind; for a dataset its element type, rank,
// column count and every attribute with its value when a string (units, frame, order, ...); for
// a group its attributes' names and types (their values, such as interval_s, are the run's).
struct Object {
  std::string kind;
  std::map<std::string, std::string> attributes;  // name -> type, or type=value for dataset strings
  bool operator==(const Object& o) const { return kind == o.kind && attributes == o.attributes; }
};
using Layout = std::map<std::string, Object>;  // path (frame numbers as NNNNNN) -> object

std::string type_text(hid_t t) {
  const H5T_class_t c = H5Tget_class(t);
  const std::string size = std::to_string(H5Tget_size(t));
  switch (c) {
    case H5T_FLOAT: return "float" + size;
    case H5T_INTEGER: return (H5Tget_sign(t) == H5T_SGN_NONE ? "uint" : "int") + size;
    case H5T_STRING: return H5Tis_variable_str(t) > 0 ? "vlen-string" : "string" + size;
    default: return "class" + std::to_string(static_cast<int>(c));
  }
}

struct Visit {
  Layout* layout;
  std::string current;
  bool dataset = false;
};

herr_t describe_attribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto& v = *static_cast<Visit*>(data);
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  const hid_t space = H5Aget_space(a);
  std::string text = type_text(t) + (H5Sget_simple_extent_ndims(space) > 0 ? "[]" : "");
  if (v.dataset && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0 &&
      H5Sget_simple_extent_ndims(space) == 0) {
    char* s = nullptr;
    if (H5Aread(a, t, &s) >= 0 && s) text += "=" + std::string(s);
    H5free_memory(s);
  }
  (*v.layout)[v.current].attributes[name] = text;
  H5Sclose(space);
  H5Tclose(t);
  H5Aclose(a);
  return 0;
}

herr_t describe_object(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto& v = *static_cast<Visit*>(data);
  static const std::regex frame_number("frames/[0-9]{6}");
  v.current = std::regex_replace(std::string(name), frame_number, "frames/NNNNNN");
  v.dataset = info->type == H5O_TYPE_DATASET;
  Object& o = (*v.layout)[v.current];
  o.attributes.clear();
  const hid_t obj = H5Oopen(root, name, H5P_DEFAULT);
  if (v.dataset) {
    const hid_t t = H5Dget_type(obj);
    const hid_t space = H5Dget_space(obj);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    o.kind = "dataset " + type_text(t) + " rank " + std::to_string(rank) +
             (rank == 2 ? " cols " + std::to_string(dims[1]) : "");
    H5Sclose(space);
    H5Tclose(t);
  } else {
    o.kind = info->type == H5O_TYPE_GROUP ? "group" : "other";
  }
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, describe_attribute, &v);
  H5Oclose(obj);
  return 0;
}

Layout layout_of(const std::string& path) {
  Layout layout;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  if (f < 0) return layout;
  Visit v{&layout, {}, false};
  H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, describe_object, &v, H5O_INFO_BASIC);
  H5Fclose(f);
  return layout;
}

class LogLayout : public ::testing::Test {
 protected:
  static fs::path dir;
  static std::string cli_file, node_log;
  static double node_dt;  // s

  // Both files once for the suite: a CLI run of the tiny dig with frames, and a node log of the
  // same scene with a reset in it, each on its own schedule.
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("soil_dem_log_layout_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    {
      scene::SceneConfig cfg = tiny_dig();
      cfg.outputs.timeseries.reset();
      cfg.outputs.traces.reset();
      cfg.outputs.frames->interval = 0.005;
      Simulation sim(cfg);
      io::OutputSet out(cfg.outputs, (dir / "cli").string(), sim);
      cli_file = (dir / "cli" / cfg.outputs.frames->file).string();
      out.on_step(sim);
      for (int k = 0; k < 80; ++k) {
        sim.step();
        out.on_step(sim);
      }
      out.finish(sim);
    }
    {
      const scene::SceneConfig cfg = tiny_dig();
      session::DigSession s(cfg);
      node_dt = s.dt();
      s.command(tool::robot_tool_trajectory(std::get<scene::RobotToolConfig>(cfg.tools.front().source), s.robot()),
                s.time());
      node_log = (dir / "node" / "dig.h5").string();
      fs::create_directories(dir / "node");
      session::DigLogOptions options;
      options.frame_interval = 0.005;
      options.series_interval = 0.001;
      options.parameters = {{"log_interval", "0.005"}, {"log_series_rate", "1000"}};
      options.scene_text = "name: tiny dig\n";
      session::DigLog log(node_log, s, options);
      log.append();
      log.write_frame();
      const auto run = [&](int steps) {
        for (int k = 1; k <= steps; ++k) {
          s.step();
          log.accumulate();
          if (k % 8 == 0) log.append();
          if (k % 40 == 0) log.write_frame();
        }
      };
      run(80);
      log.append();  // at the step just written: no second row
      s.reset();
      log.append_reset();
      log.append();
      run(40);
      for (const auto& [name, value] : s.dig_figures().named()) {
        char text[64];
        std::snprintf(text, sizeof text, "%.9g", value);
        log.set_attribute("dig:" + name, text);
      }
      log.close();
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
};
fs::path LogLayout::dir;
std::string LogLayout::cli_file, LogLayout::node_log;
double LogLayout::node_dt = 0;

TEST_F(LogLayout, NodeLogSharesTheCliLayout) {
  const Layout cli = layout_of(cli_file), node = layout_of(node_log);
  // The CLI's file holds what the comparison is about: particle frames, the bucket's series and
  // surface, and the root attributes.
  for (const char* p : {"frames", "frames/NNNNNN/position", "tools/bucket/series/mean_force",
                        "tools/bucket/series/power", "tools/bucket/series/fill_count",
                        "tools/bucket/surface/normal_stress_Pa"})
    EXPECT_TRUE(cli.count(p)) << "the CLI's frames file has no " << p;
  // The root is not visited as an object: compare its attributes directly below.
  const auto root_attributes = [](const std::string& path) {
    Layout l;
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    Visit v{&l, "/", false};
    H5Aiterate2(f, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, describe_attribute, &v);
    H5Fclose(f);
    return l["/"].attributes;
  };
  const auto cli_root = root_attributes(cli_file);
  EXPECT_GE(cli_root.size(), 15u);
  EXPECT_EQ(root_attributes(node_log), cli_root);

  // What only the node writes (dig_log.h): its groups, and two attributes on the bucket's series.
  const std::set<std::string> node_only{"log",
                                        "series",
                                        "series/joint_states",
                                        "series/joint_states/time",
                                        "series/joint_states/position",
                                        "series/joint_states/velocity",
                                        "series/joint_states/effort",
                                        "series/resets",
                                        "series/resets/time"};
  const std::set<std::string> node_only_series_attributes{"world_frame", "body_frame"};
  for (const auto& [path, object] : cli) {
    const auto it = node.find(path);
    if (it == node.end()) {
      ADD_FAILURE() << "the node's log has no " << path;
      continue;
    }
    Object expected = object;
    if (path == "tools/bucket/series")
      for (const auto& a : node_only_series_attributes) expected.attributes[a] = "vlen-string";
    EXPECT_EQ(it->second.kind, expected.kind) << path;
    EXPECT_EQ(it->second.attributes, expected.attributes) << path;
  }
  std::set<std::string> extra;
  for (const auto& [path, object] : node)
    if (!cli.count(path)) extra.insert(path);
  EXPECT_EQ(extra, node_only);
  for (const auto& path : extra) {
    const Object& o = node.at(path);
    if (o.kind.rfind("dataset float", 0) == 0) {
      EXPECT_TRUE(o.attributes.count("units")) << path << " has no units";
    }
  }
  // The node's old series are gone: the bucket, its fill and the energy are in the tool series.
  for (const char* old : {"series/bucket", "series/fill", "series/energy"}) EXPECT_FALSE(node.count(old)) << old;
  // The torques say which point they are about (the node's world wrench topic differs).
  EXPECT_EQ(node.at("tools/bucket/series/mean_torque").attributes.at("reference_point"),
            "vlen-string=tool body origin (bucket link origin)");
}

// The node log's rows: one joint row per tool series row at the same time, a reset that drops
// the steps before it and restarts the work, and no second row at a step already written.
TEST_F(LogLayout, NodeLogRowsPairJointsWithTheToolSeries) {
  const hid_t f = H5Fopen(node_log.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << node_log;
  const auto read = [&](const char* name) {
    std::vector<double> v;
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    EXPECT_GE(d, 0) << name;
    if (d < 0) return v;
    const hid_t sp = H5Dget_space(d);
    v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
    EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
    H5Sclose(sp);
    H5Dclose(d);
    return v;
  };
  const auto t_tool = read("/tools/bucket/series/time");
  const auto t_joint = read("/series/joint_states/time");
  const auto span = read("/tools/bucket/series/mean_duration");
  const auto work = read("/tools/bucket/series/work");
  const auto resets = read("/series/resets/time");
  H5Fclose(f);
  // 1 + 10 rows, the reset's row, 5 rows after it.
  ASSERT_EQ(t_tool.size(), 17u);
  EXPECT_EQ(t_joint, t_tool);
  ASSERT_EQ(resets.size(), 1u);
  EXPECT_EQ(t_tool[11], resets[0]);  // the state right after the reset, at its time
  EXPECT_EQ(span[0], 0.0);
  EXPECT_EQ(span[11], 0.0);  // the steps before the reset are not averaged into it
  EXPECT_EQ(work[11], 0.0);  // a new run
  for (std::size_t r = 1; r < t_tool.size(); ++r) {
    EXPECT_GT(t_tool[r], t_tool[r - 1] - 1e-12) << r;
    if (r != 11) {
      EXPECT_NEAR(span[r], 8 * node_dt, 1e-12) << r;
    }
  }
}

// The one Python reader opens both files and the scripts built on it read them.
TEST_F(LogLayout, PythonReaderReadsBothFiles) {
  const std::string cmd = std::string("/usr/bin/python3 '") + SOIL_DEM_SOURCE_DIR +
                          "/test/scripts/soil_dem_h5_check.py' '" + cli_file + "' '" + node_log + "' '" +
                          (dir / "plots").string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
  EXPECT_NE(out.find("soil_dem_h5_check: ok"), std::string::npos) << out;
}

}  // namespace
}  // namespace soil_dem
