// Every HDF5 file the engine writes follows the conventions of its one HDF5 layer
// (src/engine/io/h5.h): strings are variable-length UTF-8, every floating-point dataset names its
// units, and no object carries a time stamp (the same run gives the same bytes). Checked by
// walking every object of a frames file (particles, contacts, a tool's series and surface) and of
// a saved bed.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "soil_dem/io/output_set.h"
#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using namespace test_scenes;

struct Walk {
  std::vector<std::string> problems;
  int datasets = 0, attributes = 0;
};

herr_t check_attribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto& w = *static_cast<Walk*>(data);
  ++w.attributes;
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  if (H5Tget_class(t) == H5T_STRING && (H5Tis_variable_str(t) <= 0 || H5Tget_cset(t) != H5T_CSET_UTF8))
    w.problems.push_back(std::string("attribute '") + name + "' is not a variable-length UTF-8 string");
  H5Tclose(t);
  H5Aclose(a);
  return 0;
}

herr_t check_object(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto& w = *static_cast<Walk*>(data);
  const std::string where = std::string("'") + name + "'";
  if (info->ctime != 0 || info->mtime != 0) w.problems.push_back(where + " carries a time stamp");
  const hid_t o = H5Oopen(root, name, H5P_DEFAULT);
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, check_attribute, &w);
  if (info->type == H5O_TYPE_DATASET) {
    ++w.datasets;
    const hid_t t = H5Dget_type(o);
    if (H5Tget_class(t) == H5T_FLOAT && H5Aexists(o, "units") <= 0)
      w.problems.push_back(where + " is a floating-point dataset without units");
    H5Tclose(t);
  }
  H5Oclose(o);
  return 0;
}

Walk walk(const std::string& path) {
  Walk w;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  if (f < 0) return w;
  H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, check_object, &w, H5O_INFO_ALL);
  H5Fclose(f);
  return w;
}

tool::TriangleMesh plate(double half) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(-half, -half, 0), Vec3(half, -half, 0), Vec3(half, half, 0), Vec3(-half, half, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(Hdf5Conventions, FramesToolSeriesSurfaceAndBed) {
  const fs::path dir = fs::temp_directory_path() / ("soil_dem_h5_conventions_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto sand = material("sand", 2600, 1e7, 0.3);
  const auto steel = material("steel", 7800, 2e11, 0.3);
  scene::SceneConfig sc = sphere_on_plane(sand, steel, hertz("sand", "steel", 0.5, 0.3), 0.005, Vec3::Zero(), 1e-4,
                                          Vec3(0, 0, -9.81), Vec3(-1, -1, -1), Vec3(1, 1, 1));
  set_fraction_of_critical(sc, 0.1);
  scene::FrameOutput frames;
  frames.interval = 5e-3;
  frames.contacts = true;
  frames.compression = 1;
  sc.outputs.frames = frames;
  Simulation sim(sc);
  const auto spin = [](double t) {
    ToolState s;
    s.T_world_body.linear() = Eigen::AngleAxisd(2.0 * t, Vec3::UnitZ()).toRotationMatrix();
    s.T_world_body.translation() = Vec3(0, 0, -0.01);
    s.w_world = Vec3(0, 0, 2.0);
    return s;
  };
  sim.add_tool(ToolBody("plate", plate(0.1), 0.01, 1), spin);
  {
    io::OutputSet out(sc.outputs, dir.string(), sim);
    out.on_step(sim);
    while (sim.time() < 0.02) {
      sim.step();
      out.on_step(sim);
    }
    out.finish(sim);
  }
  const std::string bed = (dir / "bed.h5").string();
  sim.save_bed(bed);

  for (const std::string& path : {(dir / "frames.h5").string(), bed}) {
    const Walk w = walk(path);
    EXPECT_GT(w.datasets, 10) << path;
    EXPECT_GT(w.attributes, 10) << path;
    for (const auto& p : w.problems) ADD_FAILURE() << path << ": " << p;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace soil_dem
