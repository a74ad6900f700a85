#include "soil_dem/io/surface_writer.h"

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <functional>

namespace soil_dem::io {

namespace {

// Owns one HDF5 identifier.
struct Id {
  hid_t id = H5I_INVALID_HID;
  herr_t (*closer)(hid_t) = nullptr;
  Id(hid_t i, herr_t (*c)(hid_t)) : id(i), closer(c) {}
  ~Id() {
    if (id >= 0 && closer) closer(id);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id; }
};

class Writer {
 public:
  explicit Writer(std::string path) : path_(std::move(path)) {}
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void ok(herr_t r, const char* what) const {
    if (r < 0) fail(what);
  }
  [[noreturn]] void fail(const std::string& what) const {
    H5Eclear2(H5E_DEFAULT);
    throw Error(path_ + ": HDF5 " + what + " failed");
  }

  void string_attr(hid_t loc, const char* name, const std::string& value) const {
    Id type(check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
    ok(H5Tset_size(type, value.size() + 1), "H5Tset_size");
    Id space(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    Id a(check(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), std::string("H5Acreate2 '") + name + "'"),
         H5Aclose);
    ok(H5Awrite(a, type, value.c_str()), "H5Awrite");
  }
  void double_attr(hid_t loc, const char* name, double value) const {
    Id space(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    Id a(check(H5Acreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT),
               std::string("H5Acreate2 '") + name + "'"),
         H5Aclose);
    ok(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "H5Awrite");
  }
  // rows x cols (cols 0: one-dimensional).
  void dataset(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
               hsize_t rows, hsize_t cols, const std::string& units) const {
    const hsize_t dims[2] = {rows, cols};
    Id space(check(H5Screate_simple(cols > 0 ? 2 : 1, dims, nullptr), "H5Screate_simple"), H5Sclose);
    Id d(check(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
               "H5Dcreate2 '" + name + "'"),
         H5Dclose);
    if (rows > 0) ok(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
    if (!units.empty()) string_attr(d, "units", units);
  }

 private:
  std::string path_;
};

}  // namespace

std::vector<SurfaceField> surface_fields(const ToolBody& tool) {
  const SurfaceLoad& L = tool.surface_load;
  std::vector<SurfaceField> out;
  out.push_back({"normal_stress_Pa", "Pa", L.normal_stress(tool.mesh())});
  out.push_back({"tangential_stress_Pa", "Pa", L.tangential_stress(tool.mesh())});
  out.push_back({"friction_work_J", "J", L.friction_work});
  out.push_back({"time_at_limit_s", "s", L.time_at_limit});
  out.push_back({"wear_volume_m3", "m^3", L.wear_volume(tool.wear)});
  return out;
}

void write_tool_surface_hdf5(const std::string& path, const ToolBody& tool) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Writer w(path);
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  Id file(w.check(exists ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                         : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                  exists ? "H5Fopen" : "H5Fcreate"),
          H5Fclose);
  const std::string group = "/tools/" + tool.name() + "/surface";
  if (H5Lexists(file, "/tools", H5P_DEFAULT) > 0 && H5Lexists(file, ("/tools/" + tool.name()).c_str(), H5P_DEFAULT) > 0 &&
      H5Lexists(file, group.c_str(), H5P_DEFAULT) > 0) {
    w.ok(H5Ldelete(file, group.c_str(), H5P_DEFAULT), "H5Ldelete");
  }
  H5Eclear2(H5E_DEFAULT);
  Id lcpl(w.check(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate"), H5Pclose);
  w.ok(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group");
  Id g(w.check(H5Gcreate2(file, group.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2 '" + group + "'"),
       H5Gclose);
  w.double_attr(g, "elapsed_s", tool.surface_load.elapsed);
  w.double_attr(g, "wear_coefficient", tool.wear.coefficient);
  w.double_attr(g, "wear_hardness_Pa", tool.wear.hardness);

  const tool::TriangleMesh& mesh = tool.mesh();
  std::vector<double> xyz;
  xyz.reserve(3 * mesh.num_vertices());
  for (const auto& v : mesh.vertices) xyz.insert(xyz.end(), {v.x(), v.y(), v.z()});
  w.dataset(g, "vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, xyz.data(), mesh.num_vertices(), 3, "m");
  std::vector<std::uint32_t> idx;
  idx.reserve(3 * mesh.num_triangles());
  for (const auto& t : mesh.triangles) idx.insert(idx.end(), {t[0], t[1], t[2]});
  w.dataset(g, "triangles", H5T_STD_U32LE, H5T_NATIVE_UINT32, idx.data(), mesh.num_triangles(), 3, "");
  for (const auto& f : surface_fields(tool)) {
    w.dataset(g, f.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, f.values.data(), f.values.size(), 0, f.units);
  }
  w.ok(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
}

}  // namespace soil_dem::io
