#pragma once
/**
 * @file field.h
 * The measurements of a computed velocity field, shared by both continuum
 * models (the local solver's u, the nonlocal solver's w): the zone on the
 * interface, the L1 distance from the exact zero-width solution, and
 * samples at points (grid.csv, the zone's profiles). A field is a scalar
 * continuous Lagrange function on a distributed triangulation of the disk,
 * in the units of its geometry; every function is collective.
 */

#include <deal.II/base/point.h>

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/fe/mapping.h>

#include <deal.II/lac/generic_linear_algebra.h>

#include <shearzone/continuum/zone.h>
#include <shearzone/geometry/split_cylinder.h>

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <vector>

namespace shearzone::continuum
{
  /// A scalar velocity field and the disk it lives on.
  struct ScalarField
  {
    /// the field's DOFs (a scalar FE_Q on the disk's mesh; material ids 1, 2)
    const dealii::DoFHandler<2> &dofs;
    /// the field, ghosted
    const dealii::LinearAlgebraPETSc::MPI::Vector &values;
    const dealii::Mapping<2> &mapping;
    /// the disk, in the field's length unit
    const geometry::SplitCylinder &geometry;
  };

  /**
   * The zone on the interface (both of the paper's points): samples at the
   * Gauss points (degree + 1 per face) of the interface faces, taken from
   * the finer side (material 1 where both are equally fine), the shear
   * rate averaged over the two sides; @p wall_speed is V in the field's
   * units.
   */
  ZoneMeasurement measure_zone(const ScalarField &u, double wall_speed);

  /**
   * integral of |u - u_exact| dA / (V R), u_exact = +-V/2 on either side
   * of the exact path @p exact (about the area between the computed and
   * the exact zone, over R).
   */
  double l1_error(const ScalarField &u, const geometry::ExactPath &exact,
                  double wall_speed);

  /// The value and gradient (d/dx, d/dy) of a field at a point, and the
  /// smallest material id of the cells holding it.
  struct PointSample
  {
    double value = 0.;
    std::array<double, 2> gradient{{0., 0.}};
    unsigned int material = 0;
  };

  /**
   * The field at @p points (given on the first process; the others pass
   * theirs, usually none): on the first process one entry per point, empty
   * for a point outside the mesh, the mean of the cells' values for a point
   * on a face or vertex; on the others their own points' entries.
   */
  std::vector<std::optional<PointSample>>
  sample_at_points(const ScalarField &u, const std::vector<dealii::Point<2>> &points);
  /**
   * The zone's widths at the stations of its centre line A -> P -> B
   * through the crossing @p crossing (geometry/zone_width.h: the distance
   * between the levels u = -V/4 and +V/4 along each station's normal), at
   * the @p fractions of each segment from P, each over its material's
   * grain diameter @p d (in the field's length unit), in the form of the
   * validation report's zone_width_over_d: {"material1": [{"s_over_R",
   * "width", "err": null}, ...], "material2": [...]}, width null where
   * the levels are not reached. u is sampled every quarter diameter (at
   * least every 0.7 R / 400) over +-0.7 R; @p wall_speed is V in the
   * field's units.
   */
  nlohmann::json zone_widths_over_d(const ScalarField &u,
                                    const geometry::Point2 &crossing,
                                    const std::vector<double> &fractions,
                                    const std::array<double, 2> &d,
                                    double wall_speed = 1.);
} // namespace shearzone::continuum
