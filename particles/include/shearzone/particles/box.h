#pragma once
/**
 * @file box.h
 * The simulation box: an axis-aligned box [0, L_x) x [0, L_y) x [0, L_z),
 * periodic or not in each direction, with optional Lees-Edwards (sheared
 * periodic) images.
 *
 * Lees-Edwards convention: flow along x, gradient along y. The image of the
 * box above (y + L_y) is displaced by the offset delta along x and moves with
 * the velocity shear_velocity = gamma_dot L_y along x; the streaming
 * velocity is u_x(y) = gamma_dot (y - L_y / 2).
 */

#include <shearzone/particles/vec3.h>

#include <array>
#include <cmath>

namespace shearzone::particles
{
  /// The box, its periodicity and the Lees-Edwards state.
  struct Box
  {
    /// edge lengths L_x, L_y, L_z (m)
    Vec3 length{1., 1., 1.};
    /// periodic in x, y, z
    std::array<bool, 3> periodic{{true, true, true}};
    /// Lees-Edwards images across y (requires periodic x and y)
    bool lees_edwards = false;
    /// Lees-Edwards shear rate gamma_dot (1/s)
    double shear_rate = 0.;
    /// current Lees-Edwards offset delta of the upper image along x,
    /// in [0, L_x) (m)
    double offset = 0.;

    /// Velocity gamma_dot L_y of the upper image relative to the box (m/s).
    double shear_velocity() const { return shear_rate * length.y; }

    /// Volume L_x L_y L_z (m^3).
    double volume() const { return length.x * length.y * length.z; }

    /**
     * The separation a - b reduced to its nearest image, and the number of
     * Lees-Edwards images crossed (-1, 0, 1): the image of b used is
     * b + n_y (delta, L_y, 0), whose velocity is v_b + n_y (gamma_dot L_y,
     * 0, 0). Valid when both points lie within half an edge of the box.
     */
    Vec3 separation(const Vec3 &a, const Vec3 &b, int &n_y) const
    {
      // Positions lie within half an edge of the box (they are wrapped at
      // every neighbour-list build), so one image shift suffices; branches
      // are cheaper than rounding.
      Vec3 d = a - b;
      n_y = 0;
      if (periodic[1])
        {
          if (d.y > 0.5 * length.y)
            n_y = 1;
          else if (d.y < -0.5 * length.y)
            n_y = -1;
          if (n_y != 0)
            {
              d.y -= n_y * length.y;
              if (lees_edwards)
                d.x -= n_y * offset;
              else
                n_y = 0;
            }
        }
      if (periodic[0])
        {
          // after a Lees-Edwards shift d.x may be up to 1.5 L_x away
          while (d.x > 0.5 * length.x)
            d.x -= length.x;
          while (d.x < -0.5 * length.x)
            d.x += length.x;
        }
      if (periodic[2])
        {
          if (d.z > 0.5 * length.z)
            d.z -= length.z;
          else if (d.z < -0.5 * length.z)
            d.z += length.z;
        }
      return d;
    }

    /// Advance the Lees-Edwards offset by gamma_dot L_y dt, kept in [0, L_x).
    void advance_offset(const double dt)
    {
      offset += shear_velocity() * dt;
      offset -= std::floor(offset / length.x) * length.x;
    }
  };
} // namespace shearzone::particles
