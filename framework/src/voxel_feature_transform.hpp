#pragma once
// The exact Euclidean feature transform of an occupancy grid: for every cell, an occupied cell
// whose centre is nearest to its centre (Felzenszwalb & Huttenlocher's lower envelope of
// parabolas, one pass per axis, carrying the site along with the squared distance). It is the
// voxel worlds' distance field (docs/collision.md, "Distances"): O(1) approximate nearest
// obstacles for the trajectory-aware sampler, built once per world on first use.
#include <cstdint>
#include <vector>

namespace mavplan::detail {

struct CellBits;

// Over the grid padded by `pad` cells on every side (nx + 2 pad, ...; cell (pad, pad, pad) is
// the grid's (0, 0, 0)), per cell in x-fastest order ((z * ny + y) * nx + x), the index of a
// nearest occupied cell in the same padded order (ties broken arbitrarily); -1 everywhere when
// no cell is occupied. The padded grid must have fewer than 2^31 cells. Costs 12 bytes per
// cell while it runs and 4 per cell kept.
std::vector<std::int32_t> nearestOccupiedCells(const CellBits& occupied, std::int64_t pad = 0);

}  // namespace mavplan::detail
