#pragma once
// Particles in space-filling-curve order: the pair pass reads each particle's neighbours' state,
// and with particles stored in random order (a random insertion) those reads jump across the
// whole state once it outgrows the caches. Along a Morton curve of cells about a diameter wide,
// the neighbours of a particle mostly lie within a few hundred entries of it.
#include <cstddef>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem {

// The order (new index k takes old index order[k]) along a Morton curve of cubic cells of side
// `cell` counted from the corner lo (2^21 cells per axis; positions beyond share the last); ties
// keep their index order, so the result depends on the positions only (deterministic).
std::vector<std::size_t> morton_order(const std::vector<Vec3>& position, const Vec3& lo, double cell);

}  // namespace soil_dem
