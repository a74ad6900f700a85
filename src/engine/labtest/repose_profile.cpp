#include "soil_dem/labtest/repose_profile.h"

#include <algorithm>
#include <cmath>

namespace soil_dem::labtest {

namespace {

// Least-squares line through the fitted bins' points.
void fit_line(SectorProfile& p) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const ProfileBin& b : p.bins) {
    if (!b.fitted) continue;
    n += 1;
    sx += b.radius;
    sy += b.height;
    sxx += b.radius * b.radius;
    sxy += b.radius * b.height;
  }
  p.points = static_cast<int>(n);
  const double det = n * sxx - sx * sx;
  // Three points at least: two always lie on a line and say nothing about the scatter.
  if (p.points < 3 || !(det > 0)) return;
  p.slope = (n * sxy - sx * sy) / det;
  p.intercept = (sy - p.slope * sx) / n;
  p.angle = std::atan(-p.slope);
  p.ok = true;
}

}  // namespace

HeapProfile heap_profile(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                         const ProfileSettings& s) {
  HeapProfile heap;
  heap.sectors.resize(static_cast<std::size_t>(s.sectors));
  const double w = s.bin_width;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double dx = centres[i].x() - s.centre_x, dy = centres[i].y() - s.centre_y;
    const double r = std::hypot(dx, dy);
    const double top = centres[i].z() + radii[i] - s.floor;
    heap.height = std::max(heap.height, top);
    // atan2 in (-pi, pi]; the sector index from the +x direction, counter-clockwise.
    double phi = std::atan2(dy, dx);
    if (phi < 0) phi += 2 * M_PI;
    const int k = std::min(s.sectors - 1, static_cast<int>(phi / (2 * M_PI) * s.sectors));
    const std::size_t j = static_cast<std::size_t>(r / w);
    std::vector<ProfileBin>& bins = heap.sectors[k].bins;
    if (bins.size() <= j) bins.resize(j + 1);
    ProfileBin& b = bins[j];
    if (b.count == 0 || top > b.height) b.height = top, b.radius = r;
    ++b.count;
  }
  double sum = 0, foot = 0;
  for (SectorProfile& p : heap.sectors) {
    // The heap ends at the first bin past the crest (the sector's highest bin) that holds grains
    // but none above the toe height. Bins nearer the axis are no end: there a sector's bins are
    // too small to hold a grain's centre every time, and the one they hold may lie low, hidden
    // under grains centred in the next bin. Empty bins past the crest are no end either; past
    // the last grain (no grains on the floor around the heap) it ends at the last bin's outer edge.
    std::size_t crest = 0;
    for (std::size_t j = 0; j < p.bins.size(); ++j)
      if (p.bins[j].count > 0 && p.bins[j].height > p.bins[crest].height) crest = j;
    std::size_t end = crest;
    while (end < p.bins.size() && (p.bins[end].count == 0 || p.bins[end].height >= s.toe_height)) ++end;
    p.foot_radius = static_cast<double>(end) * w;
    for (std::size_t j = 0; j < end; ++j) {
      ProfileBin& b = p.bins[j];
      b.fitted = b.count > 0 && b.radius >= s.fit_from * p.foot_radius && b.radius <= s.fit_to * p.foot_radius;
    }
    fit_line(p);
    foot += p.foot_radius;
    if (!p.ok) continue;
    ++heap.fitted;
    sum += p.angle;
  }
  heap.mean_foot_radius = foot / s.sectors;
  if (heap.fitted > 0) {
    const double n = heap.fitted;
    heap.mean_angle = sum / n;
    double ss = 0;
    for (const SectorProfile& p : heap.sectors)
      if (p.ok) ss += (p.angle - heap.mean_angle) * (p.angle - heap.mean_angle);
    heap.std_angle = heap.fitted > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  }
  return heap;
}

}  // namespace soil_dem::labtest
