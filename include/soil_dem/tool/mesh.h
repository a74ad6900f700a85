// Triangle meshes of tools (the excavator bucket) and the resolution of the resource URIs that
// URDF files use for them (package://, file://, plain paths). Loaded with assimp; no ROS.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem::tool {

// Indexed triangle surface. Triangles are wound counter-clockwise seen from the side their normal
// points to (for the bucket: out of the cavity).
struct TriangleMesh {
  std::vector<Vec3> vertices;                            // m
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into `vertices`

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_triangles() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  // Unnormalised normal (b - a) x (c - a) of triangle i: its length is twice the area.
  Vec3 area_normal(std::size_t i) const;
  double area(std::size_t i) const { return 0.5 * area_normal(i).norm(); }
  double total_area() const;
  // Axis-aligned bounding box of the vertices; zero vectors for an empty mesh.
  Vec3 bbox_min() const;
  Vec3 bbox_max() const;

  // v -> T * v for every vertex.
  void transform(const Eigen::Isometry3d& T);
  // v -> scale (component-wise) * v; a negative product of the components flips the winding
  // back, so that normals keep pointing to the same side of the surface.
  void scale(const Eigen::Vector3d& s);
  // Appends `other`'s vertices and triangles (indices shifted).
  void append(const TriangleMesh& other);
};

// Where resource URIs are looked up.
struct ResourceLocator {
  // Root of this package (the folder holding package.xml). package://<name>/ resolves here when
  // <name> is this root's package name (read from its package.xml). Empty: not used.
  std::string package_root;
  // Folder against which relative plain paths resolve (typically the URDF file's folder); empty:
  // the current directory.
  std::string base_dir;
  // Colon-separated package search path, searched after package_root; defaults to the value of
  // the ROS_PACKAGE_PATH environment variable when left empty (see resolve_resource()).
  std::string ros_package_path;
};

// Returns the filesystem path of `uri`:
//   package://<name>/<rel>  -> <package folder>/<rel>: the package folder is package_root when its
//                              package.xml names <name>, else a folder found below an entry of
//                              ros_package_path (or $ROS_PACKAGE_PATH) whose package.xml names
//                              <name> (like rospack: an entry may be the package itself or hold it
//                              some levels down; CATKIN_IGNORE'd folders are skipped)
//   file:///abs/path        -> /abs/path
//   /abs/path               -> /abs/path
//   rel/path                -> base_dir/rel/path
// Throws Error naming the URI when the package cannot be found. It does not check that the
// resulting file exists (load_mesh() does).
std::string resolve_resource(const std::string& uri, const ResourceLocator& locator = {});

// Name of the package in <dir>/package.xml, or "" when there is none / it cannot be read.
std::string package_name_at(const std::string& dir);

// The nearest folder at or above `start` holding a package.xml (e.g. the package of a URDF
// file), or "" when there is none.
std::string find_package_root(const std::string& start);

// Loads every triangle of the mesh file at `path` (any format assimp reads: STL, OBJ, DAE, ...)
// with aiProcess_JoinIdenticalVertices | aiProcess_Triangulate, node transforms applied. Point and
// line primitives are dropped. Throws Error naming the path when the file is missing, unreadable,
// or holds no triangles.
TriangleMesh load_mesh_file(const std::string& path);

// A URDF <mesh filename scale> inside a <collision>/<visual> <origin>: resolves `uri`, loads it,
// applies `scale` (in the mesh's own frame) and then `origin` (mesh frame -> link frame).
TriangleMesh load_urdf_mesh(const std::string& uri, const Eigen::Vector3d& scale,
                            const Eigen::Isometry3d& origin, const ResourceLocator& locator = {});

}  // namespace soil_dem::tool
