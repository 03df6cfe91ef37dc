#pragma once
/**
 * @file neighbours.h
 * Neighbour search: a Verlet list (half list, each pair once, i < j) built
 * with cell lists, valid while no sphere has moved more than half the skin;
 * the brute-force search it is tested against; and the spatial order used
 * to sort the spheres for cache locality.
 */

#include <shearzone/particles/box.h>

#include <cstdint>
#include <utility>
#include <vector>

namespace shearzone::particles
{
  /**
   * Half Verlet list in compressed rows: the neighbours of sphere i are
   * j[start[i]] ... j[start[i+1]-1], all with j > i, each pair (i, j) with
   * |x_i - x_j| < R_i + R_j + skin at its nearest (Lees-Edwards) image,
   * except pairs of two frozen spheres. The reverse rows list, for each
   * sphere j, the entries k with j[k] = j, in increasing k, so that forces
   * can be summed per sphere in a fixed order without atomics.
   */
  class NeighbourList
  {
  public:
    /**
     * Build the list with cell lists of edge at least max(2 R) + skin.
     * @p frozen[i] != 0 marks frozen spheres. Positions must lie in the box
     * (periodic directions) or the cell grid is clamped (others).
     */
    void build(const Box &box, const std::vector<Vec3> &x,
               const std::vector<double> &radius,
               const std::vector<std::uint32_t> &frozen, double skin);

    /// row starts (size n + 1)
    std::vector<std::uint32_t> start;
    /// neighbour indices
    std::vector<std::uint32_t> j;
    /// reverse row starts (size n + 1)
    std::vector<std::uint32_t> rstart;
    /// reverse entries: indices k into j
    std::vector<std::uint32_t> rk;
    /// the sphere i of each entry k (start[i] <= k < start[i+1]), so that
    /// the pair loop can run over the entries as one flat, vectorisable loop
    std::vector<std::uint32_t> owner;

    /// Number of pairs.
    std::size_t size() const { return j.size(); }

    /// Rebuild the reverse rows and the owners from start and j.
    void build_reverse(std::size_t n);
  };

  /**
   * Every pair (i < j) with |x_i - x_j| < R_i + R_j + skin at the nearest
   * image, except frozen-frozen pairs, by testing all pairs: the oracle of
   * the tests.
   */
  std::vector<std::pair<std::uint32_t, std::uint32_t>>
  brute_force_pairs(const Box &box, const std::vector<Vec3> &x,
                    const std::vector<double> &radius,
                    const std::vector<std::uint32_t> &frozen, double skin);

  /**
   * The order that sorts the spheres by cell of the grid with cells of
   * edge at least @p cell_size (x fastest), stable within a cell: new
   * sphere i is old sphere order[i].
   */
  std::vector<std::uint32_t> spatial_order(const Box &box,
                                           const std::vector<Vec3> &x,
                                           double cell_size);
} // namespace shearzone::particles
