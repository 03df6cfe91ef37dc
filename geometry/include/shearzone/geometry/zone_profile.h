#pragma once
/**
 * @file zone_profile.h
 * The paper's measurement of a shear zone from its profile along the
 * material interface, shared by the continuum solver (samples at the Gauss
 * points of the interface faces) and the particle code (samples of the
 * coarse-grained fields): the refraction point where the shear rate on the
 * interface is largest, the zone's centre line where the velocity is
 * midway between the walls', and the angles phi1, phi2 from each to the
 * cut points. No deal.II dependency.
 */

#include <shearzone/geometry/split_cylinder.h>

#include <optional>
#include <utility>
#include <vector>

namespace shearzone::geometry
{
  /// The zone where it crosses the interface.
  struct ZoneOnInterface
  {
    /// refraction point: where the shear rate on the interface is largest
    Point2 refraction_point{{0., 0.}};
    /// angles (radians) from the refraction point to A and to B
    double phi1 = 0., phi2 = 0.;
    /// largest shear rate on the interface
    double max_shear_rate = 0.;
    /// first point of the interface where u changes sign (the centre line)
    std::optional<Point2> zero_crossing;
    /// angles (radians) from the centre-line point to A and to B
    double centre_phi1 = 0., centre_phi2 = 0.;
  };

  /**
   * Measure the zone from samples along the interface, each sorted by the
   * arc parameter s: @p rates (s, shear rate) and @p values (s, u) with u
   * the velocity relative to the mean of the walls' (so that u changes sign
   * on the centre line) and @p wall_speed V the walls' relative speed.
   *
   * The centre line is the first sign change of u, interpolated linearly.
   * The refraction point is the largest shear rate among the samples around
   * the centre line over which u is still in transition (|u| < 0.45 V;
   * all samples if u does not change sign, or if @p values and @p rates
   * are not sampled at the same s), refined by the vertex of the parabola
   * through the maximum and its neighbours. Throws std::invalid_argument
   * if @p rates is empty.
   */
  ZoneOnInterface
  measure_zone_on_interface(const SplitCylinder &geometry,
                            const std::vector<std::pair<double, double>> &rates,
                            const std::vector<std::pair<double, double>> &values,
                            double wall_speed);
} // namespace shearzone::geometry
