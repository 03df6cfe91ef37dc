#pragma once
/**
 * @file zone_width.h
 * The zone's width and velocity profiles across it, one definition for the
 * DEM's coarse-grained fields and the continuum's sampled solution: the
 * centre line is the polyline A -> P -> B through the point P where u
 * changes sign on the interface; a station is a point of one of its two
 * segments, at a fraction of the segment's length from P; the profile is u
 * along the segment's normal there (oriented towards the upper wall, where
 * u = +V/2); the width is the distance between the levels u = -V/4 and
 * u = +V/4 (25 % and 75 % of the walls' velocity jump) around the zero
 * crossing nearest the station. Lengths in units of R, u in units of V.
 * No deal.II dependency.
 */

#include <shearzone/geometry/split_cylinder.h>

#include <cstddef>
#include <optional>
#include <vector>

namespace shearzone::geometry
{
  /// A scalar field on a regular grid: value at (x0 + i dx, y0 + j dy) in
  /// row j * nx + i (x fastest), with a validity flag per node.
  struct GridField
  {
    double x0 = 0., y0 = 0., dx = 1., dy = 1.;
    std::size_t nx = 0, ny = 0;
    std::vector<double> value;
    std::vector<unsigned char> valid;

    /// Bilinear interpolation at @p x; empty outside the grid or where a
    /// corner of its cell is invalid.
    std::optional<double> at(const Point2 &x) const;

    /**
     * The field of a table listing the nodes row by row (x fastest), as
     * fields.csv and grid.csv do. Throws std::invalid_argument if the
     * coordinates do not form such a regular grid.
     */
    static GridField from_nodes(const std::vector<double> &x,
                                const std::vector<double> &y,
                                const std::vector<double> &value,
                                const std::vector<unsigned char> &valid);
  };

  /// A station of the centre line.
  struct Station
  {
    /// material of the segment: 1 (A to P) or 2 (P to B)
    unsigned int material = 1;
    /// signed distance from P along the centre line, > 0 towards B
    double s = 0.;
    /// the point and the unit normal of its segment (towards y > 0)
    Point2 point{{0., 0.}}, normal{{0., 1.}};
  };

  /**
   * Stations on the segments A -> P and P -> B at the @p fractions (each in
   * (0, 1)) of each segment's length from P, material 1's first (from P
   * outwards), then material 2's. Throws std::invalid_argument for a
   * fraction outside (0, 1) or P at a cut point.
   */
  std::vector<Station> zone_stations(const SplitCylinder &geometry,
                                     const Point2 &crossing,
                                     const std::vector<double> &fractions);

  /// u along a station's normal: samples at n (distance along the normal),
  /// empty where the field is not defined.
  struct Profile
  {
    std::vector<double> n;
    std::vector<std::optional<double>> u;
  };

  /// Sample @p u at n = -half_length, ..., +half_length in steps of @p step
  /// along the station's normal.
  Profile sample_profile(const GridField &u, const Station &station,
                         double half_length, double step);

  /**
   * The width between the levels -level and +level (u in units of V) around
   * the sign change of u nearest n = 0, interpolated linearly; empty if u
   * does not change sign or a level is not reached before the samples end
   * or become undefined.
   */
  std::optional<double> zone_width(const Profile &profile, double level = 0.25);
} // namespace shearzone::geometry
