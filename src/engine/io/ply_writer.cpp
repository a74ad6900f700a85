#include "soil_dem/io/ply_writer.h"

#include <cstdio>
#include <memory>

#include "soil_dem/io/surface_writer.h"

namespace soil_dem::io {

void write_tool_surface_ply(const std::string& path, const ToolBody& tool) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), std::fclose);
  if (!f) throw Error(path + ": cannot create PLY file");
  const tool::TriangleMesh& mesh = tool.mesh();
  const std::vector<SurfaceField> fields = surface_fields(tool);
  std::FILE* o = f.get();
  std::fprintf(o, "ply\nformat ascii 1.0\n");
  std::fprintf(o, "comment soil_dem tool surface '%s', body frame, m\n", tool.name().c_str());
  std::fprintf(o, "comment elapsed_s %.17g\n", tool.surface_load.elapsed);
  std::fprintf(o, "element vertex %zu\n", mesh.num_vertices());
  std::fprintf(o, "property float x\nproperty float y\nproperty float z\n");
  std::fprintf(o, "element face %zu\n", mesh.num_triangles());
  std::fprintf(o, "property list uchar int vertex_indices\n");
  for (const auto& fl : fields) std::fprintf(o, "property float %s\n", fl.name.c_str());
  std::fprintf(o, "end_header\n");
  for (const auto& v : mesh.vertices) std::fprintf(o, "%.9g %.9g %.9g\n", v.x(), v.y(), v.z());
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
    const auto& tri = mesh.triangles[t];
    std::fprintf(o, "3 %u %u %u", tri[0], tri[1], tri[2]);
    for (const auto& fl : fields) std::fprintf(o, " %.9g", fl.values[t]);
    std::fprintf(o, "\n");
  }
  if (std::ferror(o)) throw Error(path + ": write error");
  if (std::fclose(f.release()) != 0) throw Error(path + ": cannot close PLY file");
}

}  // namespace soil_dem::io
