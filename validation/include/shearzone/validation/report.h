#pragma once
/**
 * @file report.h
 * The validation report of a campaign from what its runs left: each DEM
 * run beside each continuum model and Snell's law, the velocity profiles
 * and zone widths at the stations, the verdicts; report.json and
 * profiles.csv, then the page (scripts/validation_report.py).
 */

#include <shearzone/geometry/zone_width.h>
#include <shearzone/validation/campaign.h>

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace shearzone::validation
{
  /// A sphere of spheres.csv: position (in R) and material (1 or 2).
  struct SphereMaterial
  {
    double x = 0., y = 0.;
    unsigned int material = 1;
  };

  /// The straight line that best separates the two materials.
  struct InterfaceFit
  {
    /// its angle alpha (degrees) and offset c / R, as the nominal one's
    double alpha_deg = 0., offset_over_R = 0.;
    /// spheres on the wrong side of it, and of the nominal line
    std::size_t misclassified = 0, misclassified_nominal = 0;
    std::size_t spheres = 0;
  };

  /**
   * The line x cos a - y sin a = c (material 1 on the side of A = (-1, 0))
   * with the fewest spheres on the wrong side, searched over a within
   * @p window_deg of @p alpha_deg (steps of 0.02 deg) and every c; ties
   * give the middle of the best range of c and the angle nearest the
   * nominal one. Throws std::invalid_argument without spheres of both
   * materials.
   */
  InterfaceFit fit_interface(const std::vector<SphereMaterial> &spheres,
                             double alpha_deg, double offset_over_R,
                             double window_deg = 6.);

  /// The centre line's crossing of an interface and its angles.
  struct CentreCrossing
  {
    geometry::Point2 point;
    /// the angles (degrees) of the lines from the point to A and to B
    /// against the interface's normal
    double phi1_deg = 0., phi2_deg = 0.;
  };

  /**
   * Where @p u (in units of V) first changes sign along the interface of
   * @p geom, sampled every @p step over the chord (as the DEM measures its
   * centre line on the nominal interface), and the angles from there;
   * empty where u does not change sign on the samples it defines.
   */
  std::optional<CentreCrossing>
  centre_crossing(const geometry::GridField &u,
                  const geometry::SplitCylinder &geom, double step);

  /// The profile of a field and of its blocks at one station.
  struct StationProfile
  {
    geometry::Station station;
    geometry::Profile mean;
    /// the standard error of u at each sample (empty without blocks)
    std::vector<std::optional<double>> error;
    std::optional<double> width, width_error;
  };

  /**
   * Profiles and widths (in the units of the station's coordinates) of
   * @p u and, if given, its @p blocks (standard errors of the block means)
   * at the stations, sampled every @p step over +-@p half_length.
   */
  std::vector<StationProfile>
  station_profiles(const geometry::GridField &u,
                   const std::vector<geometry::GridField> &blocks,
                   const std::vector<geometry::Station> &stations,
                   double half_length, double step);

  /**
   * Write DIR/report/report.json and profiles.csv from the finished runs
   * and solves, then draw the page with scripts/validation_report.py.
   * Returns the report (report.json's content).
   */
  nlohmann::json write_report(const Campaign &campaign);
} // namespace shearzone::validation
