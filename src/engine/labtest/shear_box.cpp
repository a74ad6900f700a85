#include "soil_dem/labtest/shear_box.h"

namespace soil_dem::labtest {

namespace {

// The four sides of a rectangular tube between z0 and z1 (half sizes hx, hy), with shared corner
// vertices so that the tool sees the corners as folds of one surface. Vertices 0-3 at z0, 4-7 at
// z1, counter-clockwise seen from +z.
void add_sides(tool::TriangleMesh& m, double hx, double hy, double z0, double z1) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  const double xs[4] = {-hx, hx, hx, -hx}, ys[4] = {-hy, -hy, hy, hy};
  for (double z : {z0, z1})
    for (int k = 0; k < 4; ++k) m.vertices.emplace_back(xs[k], ys[k], z);
  for (std::uint32_t k = 0; k < 4; ++k) {
    const std::uint32_t a = base + k, b = base + (k + 1) % 4, c = b + 4, d = a + 4;
    // Wound so that (b - a) x (c - a) points to the box's axis.
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({a, d, c});
  }
}

// A flat frame round the tube's ring at height z (vertices `ring`..`ring`+3), reaching `width`
// further out, its normal up (`up`) or down. The walls of a real box are thick: where the lower
// half has moved on, the grains above the opening it leaves rest on its wall's top, and the
// grains it carries out beyond the upper half are held down by that half's wall. Zero-thickness
// walls would let both escape through the shear plane, so the rims get these frames.
void add_frame(tool::TriangleMesh& m, std::uint32_t ring, double hx, double hy, double width, double z, bool up) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  const double xs[4] = {-hx - width, hx + width, hx + width, -hx - width};
  const double ys[4] = {-hy - width, -hy - width, hy + width, hy + width};
  for (int k = 0; k < 4; ++k) m.vertices.emplace_back(xs[k], ys[k], z);
  for (std::uint32_t k = 0; k < 4; ++k) {
    const std::uint32_t a = ring + k, b = ring + (k + 1) % 4, c = base + (k + 1) % 4, d = base + k;
    // The inner ring runs counter-clockwise seen from +z and the outer ring lies outside it, so
    // (a, c, b) faces up.
    if (up) {
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({a, d, c});
    } else {
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  }
}

}  // namespace

tool::TriangleMesh lower_half_mesh(const ShearBoxConfig& box, double rs, double frame) {
  tool::TriangleMesh m;
  const double hx = 0.5 * box.length + rs, hy = 0.5 * box.width + rs;
  add_sides(m, hx, hy, -rs, box.lower_height - rs);
  add_frame(m, 4, hx, hy, frame, box.lower_height - rs, true);
  // The floor on the sides' bottom ring (vertices 0-3), normal up.
  m.triangles.push_back({0, 1, 2});
  m.triangles.push_back({0, 2, 3});
  return m;
}

tool::TriangleMesh upper_half_mesh(const ShearBoxConfig& box, double gap, double rs, double frame) {
  tool::TriangleMesh m;
  const double z0 = box.lower_height + gap + rs;
  const double hx = 0.5 * box.length + rs, hy = 0.5 * box.width + rs;
  add_sides(m, hx, hy, z0, box.lower_height + gap + box.upper_height - rs);
  add_frame(m, 0, hx, hy, frame, z0, false);
  return m;
}

}  // namespace soil_dem::labtest
