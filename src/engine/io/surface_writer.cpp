#include "soil_dem/io/surface_writer.h"

#include <hdf5.h>

#include "h5.h"

#include <cstdint>
#include <filesystem>
#include <functional>

namespace soil_dem::io {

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
  const h5::File w(path);
  h5::Id file = w.open_write();
  const std::string tool_group = "/tools/" + tool.name();
  const std::string group = tool_group + "/surface";
  // Written again at the end of each run: the previous surface is replaced.
  if (w.exists(file, "/tools") && w.exists(file, tool_group) && w.exists(file, group))
    w.ok(H5Ldelete(file, group.c_str(), H5P_DEFAULT), "H5Ldelete", group);
  h5::Id g = w.create_group(file, group);
  w.attr(g, "elapsed_s", tool.surface_load.elapsed);
  w.attr(g, "wear_coefficient", tool.wear.coefficient);
  w.attr(g, "wear_hardness_Pa", tool.wear.hardness);

  const tool::TriangleMesh& mesh = tool.mesh();
  std::vector<double> xyz;
  xyz.reserve(3 * mesh.num_vertices());
  for (const auto& v : mesh.vertices) xyz.insert(xyz.end(), {v.x(), v.y(), v.z()});
  w.doubles(g, "vertices", xyz, 3, "m");
  std::vector<std::uint32_t> idx;
  idx.reserve(3 * mesh.num_triangles());
  for (const auto& t : mesh.triangles) idx.insert(idx.end(), {t[0], t[1], t[2]});
  w.dataset(g, "triangles", H5T_STD_U32LE, H5T_NATIVE_UINT32, mesh.num_triangles(), 3, idx.data(),
            "1 (vertex index)");
  for (const auto& f : surface_fields(tool)) w.doubles(g, f.name, f.values, 0, f.units);
  w.ok(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
  w.ok(file.close(), "H5Fclose");
}

}  // namespace soil_dem::io
