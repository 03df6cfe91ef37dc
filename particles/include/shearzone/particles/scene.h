#pragma once
/**
 * @file scene.h
 * The scenes of `shearzone dem`: a periodic (optionally Lees-Edwards) box
 * or a box between two rough walls of frozen spheres, filled by random
 * sequential placement.
 */

#include <shearzone/particles/engine.h>
#include <shearzone/particles/parameters.h>

#include <functional>
#include <string>

namespace shearzone::particles
{
  /**
   * Spheres of @p radii placed one by one at uniformly random positions of
   * [lo, hi) without overlap (cell grid for the overlap test), from a
   * 64-bit Mersenne twister seeded with @p seed; only positions where
   * @p inside (centre, radius) holds, if given. Throws InputError if a
   * sphere finds no place in 1e6 tries (too dense).
   */
  std::vector<Vec3> random_placement(
    const Box &box, const Vec3 &lo, const Vec3 &hi,
    const std::vector<double> &radii, std::uint64_t seed,
    const std::function<bool(const Vec3 &, double)> &inside = {});

  /// Where a split-cylinder scene lies in its box: the axis (x, y) and the
  /// radius of the wall's inner surface.
  struct CylinderFrame
  {
    /// axis position in the box (m)
    double cx = 0., cy = 0.;
    /// radius R0 inside which the free spheres are placed; wall sphere
    /// centres lie at R0 + r_max + r_min/2 + jitter (m)
    double radius = 0.;
  };

  /// The frame of the split-cylinder engine built by make_engine() from
  /// @p prm (the radius at the start, before the compression).
  CylinderFrame cylinder_frame(const DemParameters &prm);

  /**
   * The box scenes: a periodic (Lees-Edwards if Box/Shear rate is not 0)
   * box on the pressure servo of its edge, or, with @p rough_walls, a box
   * periodic in x and z between two walls of frozen spheres across y (the
   * upper one on the pressure servo). setup() is not yet called.
   */
  Engine make_box_engine(const DemParameters &prm, bool rough_walls);

  /// The split cylinder: free spheres at random inside the frame's
  /// radius, a wall of frozen spheres in two halves (groups 1, 2) around
  /// them, at rest. setup() is not yet called.
  Engine make_split_cylinder_engine(const DemParameters &prm);

  /// A scene of `shearzone dem`: how its engine is built and which driver
  /// runs it (parameters.prm = the complete parameter text).
  struct SceneType
  {
    std::function<Engine(const DemParameters &)> make_engine;
    std::function<void(const DemParameters &, const std::string &complete)> run;
  };

  /// The scene named by @p walls (the value of `Box/Walls`); throws
  /// InputError for a name no scene has.
  const SceneType &scene_type(const std::string &walls);

  /**
   * The engine of a parameter set: box, spheres, walls, servo, contact
   * model and time step (Run/Time step, or t_c/50 if 0), built by the
   * scene of `Box/Walls`. setup() is not yet called.
   */
  Engine make_engine(const DemParameters &prm);

  /// make_engine() and Engine::setup(), a SetupError turned into the
  /// InputError of bad input.
  Engine make_set_up_engine(const DemParameters &prm);
} // namespace shearzone::particles
