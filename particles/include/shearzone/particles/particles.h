#pragma once
/**
 * @file particles.h
 * The spheres, stored as one array per quantity (structure of arrays), and
 * the standard radius distribution.
 */

#include <shearzone/particles/vec3.h>

#include <cstdint>
#include <random>
#include <vector>

namespace shearzone::particles
{
  /**
   * All spheres of a run. Group 0 holds the free spheres; group g >= 1 the
   * frozen spheres of wall g - 1, which move with the wall's prescribed
   * velocity and have inverse mass and inertia zero (so that the effective
   * mass of a contact with a wall is the free sphere's mass).
   */
  struct Particles
  {
    /// centre position (m)
    std::vector<Vec3> x;
    /// velocity (m/s)
    std::vector<Vec3> v;
    /// angular velocity (1/s)
    std::vector<Vec3> w;
    /// force (N)
    std::vector<Vec3> f;
    /// torque (N m)
    std::vector<Vec3> t;
    /// radius (m)
    std::vector<double> radius;
    /// mass (kg)
    std::vector<double> mass;
    /// 1 / mass, zero for frozen spheres (1/kg)
    std::vector<double> inv_mass;
    /// 1 / (2/5 m R^2), zero for frozen spheres (1/(kg m^2))
    std::vector<double> inv_inertia;
    /// material index (into ContactParameters::friction)
    std::vector<std::uint32_t> material;
    /// 0 for free spheres, g >= 1 for wall g - 1
    std::vector<std::uint32_t> group;
    /// identity, kept through spatial sorting (0, 1, 2, ... at creation)
    std::vector<std::uint64_t> id;

    /// Number of spheres.
    std::size_t size() const { return x.size(); }

    /**
     * Append a sphere of radius @p r (m) and density @p density (kg/m^3)
     * at @p position (m) with velocity @p velocity (m/s).
     */
    void add(const Vec3 &position, double r, double density,
             unsigned int material_index, unsigned int group_index = 0,
             const Vec3 &velocity = Vec3());

    /// Reorder: the new sphere i is the old sphere order[i].
    void permute(const std::vector<std::uint32_t> &order);

    /// Number of free spheres (group 0).
    std::size_t n_free() const;
  };

  /**
   * Radii uniform in [r_min, ratio r_min] (ratio = 1.3 is the paper's
   * distribution), drawn from a 64-bit Mersenne twister seeded with @p seed
   * so that a seed gives the same radii on every machine.
   */
  std::vector<double> uniform_radii(std::size_t n, double r_min, double ratio,
                                    std::uint64_t seed);
} // namespace shearzone::particles
