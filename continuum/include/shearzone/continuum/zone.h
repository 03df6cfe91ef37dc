#pragma once
/**
 * @file zone.h
 * The shear zone as measured on the interface, cycle by cycle: the
 * refraction-point estimates (largest shear rate, centre line, the centre
 * line extrapolated to zero cell size), what one cycle of the run records,
 * and the pure functions on them (the extrapolation, the uncertainty of
 * the reported angles). No deal.II objects beyond its index type: the
 * solvers fill these (measure_zone of field.h, estimate_refraction), the
 * drivers and the output read them.
 */

#include <deal.II/base/types.h>

#include <shearzone/geometry/split_cylinder.h>

#include <limits>
#include <optional>
#include <string>

namespace shearzone::continuum
{
  /// A refraction point on the interface and the angles seen from it.
  struct RefractionEstimate
  {
    geometry::Point2 point{{0., 0.}};
    /// angles (radians) from the point to A and to B
    double phi1 = 0., phi2 = 0.;
  };

  /// What the solver measured on the interface (the paper's definitions).
  struct ZoneMeasurement
  {
    /// refraction point: where the shear rate on the interface is largest
    geometry::Point2 refraction_point{{0., 0.}};
    /// angles (radians) from the refraction point to A and to B
    double phi1 = 0., phi2 = 0.;
    /// largest shear rate on the interface (1/s)
    double max_shear_rate = 0.;
    /// first point of the interface where u changes sign (zone centre line)
    std::optional<geometry::Point2> zero_crossing;
    /// angles (radians) from the centre-line point to A and to B (set with
    /// zero_crossing)
    double centre_phi1 = 0., centre_phi2 = 0.;
    /// the size (diameter / sqrt 2) of the interface cell the zero crossing
    /// was sampled from (the finer side's), set with zero_crossing: the
    /// mesh's resolution where the centre line is measured
    double crossing_cell_size = std::numeric_limits<double>::quiet_NaN();

    /// the largest shear rate's point and angles; empty where the zone
    /// does not cross the interface
    std::optional<RefractionEstimate> largest_shear_rate() const
    {
      if (!zero_crossing)
        return std::nullopt;
      return RefractionEstimate{refraction_point, phi1, phi2};
    }

    /// the centre line's point and angles; empty where the zone does not
    /// cross the interface
    std::optional<RefractionEstimate> centre_line() const
    {
      if (!zero_crossing)
        return std::nullopt;
      return RefractionEstimate{*zero_crossing, centre_phi1, centre_phi2};
    }
  };

  /**
   * First-order Richardson extrapolation to zero cell size: the limit of a
   * quantity x(h) = x0 + C h measured as @p x_coarse on a mesh of finest
   * cell size @p h_coarse and as @p x_fine on one of @p h_fine < h_coarse.
   * For h_fine = h_coarse / 2: 2 x_fine - x_coarse. Where x converges at
   * an order below one the result lies between x_fine and the limit.
   */
  double extrapolate_to_zero_cell_size(double x_coarse,
                                       double h_coarse,
                                       double x_fine,
                                       double h_fine);

  /**
   * The estimated uncertainty of the reported angles from this cycle's
   * indicator @p change (their change since the previous cycle), the
   * previous cycle's @p previous_change and, for the extrapolated centre
   * line, the change of the centre line itself, @p centre_change: the
   * largest of @p change, a quarter of @p previous_change (a drop by more
   * than a factor of 4 in one cycle is not taken as convergence) and a
   * quarter of @p centre_change (what the first-order extrapolation leaves
   * where the centre line converges at an order of about 0.8 instead of
   * 1). A NaN @p previous_change or @p centre_change is left out; NaN
   * where @p change is NaN.
   */
  double angle_uncertainty_from_changes(double change,
                                        double previous_change,
                                        double centre_change);

  /// One cycle (initial continuation, or one adaptive refinement).
  struct CycleRecord
  {
    unsigned int cycle = 0;
    unsigned int cells = 0;
    dealii::types::global_dof_index dofs = 0;
    unsigned int newton_iterations = 0;
    double min_cell_size = 0.;
    double dissipation = 0.;
    double wall_seconds = 0.;
    /// integral of |u - u_exact| dA / (V R), u_exact = +-V/2 on either side
    /// of the exact path: about the area between the computed and the exact
    /// zone, over R
    double l1_error = 0.;
    /// the zone on this cycle's mesh (both of the paper's points)
    ZoneMeasurement zone;
    /// the centre line's point extrapolated to zero cell size from this
    /// cycle and the one before, in the cell size at the zero crossing
    /// (ZoneMeasurement::crossing_cell_size); empty on the first cycle,
    /// where either cycle's zone does not cross the interface, or where
    /// that cell size did not fall
    std::optional<RefractionEstimate> extrapolated;
    /// what is reported as the refraction point and phi1, phi2 (Mesh
    /// refinement/Refraction point estimate; the last cycle's centre line
    /// where no extrapolation exists yet); empty where the zone does not
    /// cross the interface
    std::optional<RefractionEstimate> reported;
    /// this cycle's indicator of the reported phi1, phi2 (radians): their
    /// change since the previous cycle (for the largest shear rate also
    /// their difference from the centre line's); NaN where the zone does
    /// not cross the interface, or the previous cycle has no such estimate
    double angle_change = std::numeric_limits<double>::quiet_NaN();
    /// estimated uncertainty of the reported phi1, phi2 (radians), from
    /// angle_change and the previous cycle's by
    /// angle_uncertainty_from_changes (continuum/README.md, 'How many
    /// cycles')
    double angle_uncertainty = std::numeric_limits<double>::quiet_NaN();
  };

  /**
   * Fill @p rec's extrapolated and reported refraction points and the
   * angle uncertainty from its measured zone and @p previous, the cycle
   * before (nullptr on the first), on the disk @p geometry, reporting
   * @p kind (Mesh refinement/Refraction point estimate: "extrapolated
   * centre line", "centre line" or "largest shear rate").
   */
  void estimate_refraction(CycleRecord &rec,
                           const CycleRecord *previous,
                           const geometry::SplitCylinder &geometry,
                           const std::string &kind);
} // namespace shearzone::continuum
