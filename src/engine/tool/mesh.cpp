#include "soil_dem/tool/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <system_error>

namespace soil_dem::tool {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// TriangleMesh
// ---------------------------------------------------------------------------------------------
Vec3 TriangleMesh::area_normal(std::size_t i) const {
  const auto& t = triangles.at(i);
  const Vec3& a = vertices[t[0]];
  return (vertices[t[1]] - a).cross(vertices[t[2]] - a);
}

double TriangleMesh::total_area() const {
  double sum = 0;
  for (std::size_t i = 0; i < triangles.size(); ++i) sum += area(i);
  return sum;
}

Vec3 TriangleMesh::bbox_min() const {
  if (vertices.empty()) return Vec3::Zero();
  Vec3 lo = vertices.front();
  for (const Vec3& v : vertices) lo = lo.cwiseMin(v);
  return lo;
}

Vec3 TriangleMesh::bbox_max() const {
  if (vertices.empty()) return Vec3::Zero();
  Vec3 hi = vertices.front();
  for (const Vec3& v : vertices) hi = hi.cwiseMax(v);
  return hi;
}

void TriangleMesh::transform(const Eigen::Isometry3d& T) {
  for (Vec3& v : vertices) v = T * Eigen::Vector3d(v);
}

void TriangleMesh::scale(const Eigen::Vector3d& s) {
  for (Vec3& v : vertices) v = v.cwiseProduct(Vec3(s));
  if (s.prod() < 0) {
    for (auto& t : triangles) std::swap(t[1], t[2]);
  }
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

// ---------------------------------------------------------------------------------------------
// Resource resolution
// ---------------------------------------------------------------------------------------------
std::string package_name_at(const std::string& dir) {
  if (dir.empty()) return "";
  std::ifstream in(fs::path(dir) / "package.xml");
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // The first <name> element is the package name (format 1, 2 and 3 manifests alike); comments
  // are skipped.
  std::string stripped;
  for (std::size_t pos = 0;;) {
    const std::size_t open = text.find("<!--", pos);
    if (open == std::string::npos) {
      stripped += text.substr(pos);
      break;
    }
    stripped += text.substr(pos, open - pos);
    const std::size_t close = text.find("-->", open + 4);
    if (close == std::string::npos) break;
    pos = close + 3;
  }
  const std::size_t start = stripped.find("<name>");
  if (start == std::string::npos) return "";
  const std::size_t end = stripped.find("</name>", start);
  if (end == std::string::npos) return "";
  std::string name = stripped.substr(start + 6, end - start - 6);
  const char* ws = " \t\r\n";
  name.erase(0, name.find_first_not_of(ws));
  const std::size_t last = name.find_last_not_of(ws);
  name.erase(last == std::string::npos ? 0 : last + 1);
  return name;
}

std::string find_package_root(const std::string& start) {
  if (start.empty()) return "";
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(start), ec);
  if (ec) return "";
  if (!fs::is_directory(p, ec)) p = p.parent_path();
  for (; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p / "package.xml", ec)) return p.string();
    if (p == p.root_path()) break;
  }
  return "";
}

namespace {

// Finds the folder of package `name` at or below `entry` (like rospack's crawl: a folder with a
// package.xml is a package and is not descended into; CATKIN_IGNORE and hidden folders are
// skipped). Returns "" when not found.
std::string find_package_below(const fs::path& entry, const std::string& name, int max_depth = 8) {
  std::error_code ec;
  if (!fs::is_directory(entry, ec)) return "";
  if (fs::exists(entry / "package.xml", ec)) {
    return package_name_at(entry.string()) == name ? entry.string() : "";
  }
  std::function<std::string(const fs::path&, int)> crawl = [&](const fs::path& dir, int depth) -> std::string {
    if (depth > max_depth) return "";
    std::error_code ec2;
    fs::directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec2), end;
    if (ec2) return "";
    std::vector<fs::path> subdirs;
    for (; it != end; it.increment(ec2)) {
      if (ec2) break;
      const fs::path& p = it->path();
      if (!it->is_directory(ec2) || p.filename().string().rfind('.', 0) == 0) continue;
      subdirs.push_back(p);
    }
    std::sort(subdirs.begin(), subdirs.end());
    for (const fs::path& p : subdirs) {
      if (fs::exists(p / "CATKIN_IGNORE", ec2)) continue;
      if (fs::exists(p / "package.xml", ec2)) {
        if (package_name_at(p.string()) == name) return p.string();
        continue;  // a package: not descended into
      }
      std::string found = crawl(p, depth + 1);
      if (!found.empty()) return found;
    }
    return "";
  };
  return crawl(entry, 1);
}

}  // namespace

std::string resolve_resource(const std::string& uri, const ResourceLocator& locator) {
  static const std::string kPackage = "package://";
  static const std::string kFile = "file://";
  if (uri.empty()) throw Error("empty resource URI (a mesh filename in the URDF?)");
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string rel = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (name.empty()) throw Error("resource '" + uri + "': no package name after package://");
    if (!locator.package_root.empty() && package_name_at(locator.package_root) == name) {
      return (fs::path(locator.package_root) / rel).lexically_normal().string();
    }
    std::string search = locator.ros_package_path;
    if (search.empty()) {
      const char* env = std::getenv("ROS_PACKAGE_PATH");
      if (env) search = env;
    }
    std::stringstream ss(search);
    std::string entry;
    while (std::getline(ss, entry, ':')) {
      if (entry.empty()) continue;
      const std::string dir = find_package_below(fs::path(entry), name);
      if (!dir.empty()) return (fs::path(dir) / rel).lexically_normal().string();
    }
    std::string where = "package root '" + locator.package_root + "'";
    if (!locator.package_root.empty()) {
      const std::string has = package_name_at(locator.package_root);
      where += has.empty() ? " (no readable package.xml)" : " (package '" + has + "')";
    }
    throw Error("resource '" + uri + "': package '" + name + "' not found: not the " + where +
                ", and not below any entry of ROS_PACKAGE_PATH '" + search + "'");
  }
  if (uri.rfind(kFile, 0) == 0) {
    std::string path = uri.substr(kFile.size());
    // file://localhost/abs and file:///abs
    if (path.rfind("localhost/", 0) == 0) path = path.substr(std::string("localhost").size());
    if (path.empty() || path[0] != '/') {
      // file://rel/path is not a valid URI, but is taken as relative for leniency.
      return locator.base_dir.empty() ? path : (fs::path(locator.base_dir) / path).lexically_normal().string();
    }
    return path;
  }
  if (uri.find("://") != std::string::npos) {
    throw Error("resource '" + uri + "': unsupported URI scheme (use package://, file:// or a path)");
  }
  const fs::path p(uri);
  if (p.is_absolute() || locator.base_dir.empty()) return p.string();
  return (fs::path(locator.base_dir) / p).lexically_normal().string();
}

// ---------------------------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------------------------
namespace {

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
    const auto offset = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.push_back({offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, out);
}

}  // namespace

TriangleMesh load_mesh_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("mesh file '" + path + "' does not exist");
  if (fs::is_directory(path, ec)) throw Error("mesh file '" + path + "' is a directory");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error("mesh file '" + path + "' cannot be opened for reading");
  }
  Assimp::Importer importer;
  // Only the geometry is wanted: normals, texture coordinates and colours are removed first so
  // that JoinIdenticalVertices joins by position (STL stores one normal per face, which would
  // otherwise keep the corners of differently oriented faces apart).
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS | aiComponent_TEXCOORDS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    throw Error("mesh file '" + path + "' cannot be read: " + importer.GetErrorString());
  }
  TriangleMesh raw;
  collect(scene, scene->mRootNode, aiMatrix4x4(), raw);
  if (raw.triangles.empty()) throw Error("mesh file '" + path + "' holds no triangles");
  // Weld vertices at exactly the same position (also across the file's sub-meshes), so that
  // neighbouring triangles share their vertices; unreferenced vertices are dropped.
  TriangleMesh mesh;
  std::map<std::array<double, 3>, std::uint32_t> index;
  std::vector<std::uint32_t> remap(raw.vertices.size(), UINT32_MAX);
  mesh.triangles.reserve(raw.triangles.size());
  for (const auto& t : raw.triangles) {
    std::array<std::uint32_t, 3> out{};
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& r = remap[t[k]];
      if (r == UINT32_MAX) {
        const Vec3& v = raw.vertices[t[k]];
        const auto ins = index.emplace(std::array<double, 3>{v.x(), v.y(), v.z()},
                                       static_cast<std::uint32_t>(mesh.vertices.size()));
        if (ins.second) mesh.vertices.push_back(v);
        r = ins.first->second;
      }
      out[k] = r;
    }
    mesh.triangles.push_back(out);
  }
  return mesh;
}

TriangleMesh load_urdf_mesh(const std::string& uri, const Eigen::Vector3d& scale,
                            const Eigen::Isometry3d& origin, const ResourceLocator& locator) {
  const std::string path = resolve_resource(uri, locator);
  TriangleMesh mesh;
  try {
    mesh = load_mesh_file(path);
  } catch (const Error& e) {
    if (path == uri) throw;
    throw Error(std::string(e.what()) + " (mesh '" + uri + "')");
  }
  if (!scale.allFinite() || (scale.array() == 0).any()) {
    std::ostringstream os;
    os << "mesh '" << uri << "': invalid scale (" << scale.transpose() << ")";
    throw Error(os.str());
  }
  mesh.scale(scale);
  mesh.transform(origin);
  return mesh;
}

}  // namespace soil_dem::tool
