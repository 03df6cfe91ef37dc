#pragma once
/**
 * @file mesh.h
 * Coarse quadrilateral mesh of the split-cylinder disk, generated for any
 * interface angle and offset with the gmsh API: the interface chord is a
 * mesh line (no cell straddles it), the cut points A and B are vertices, and
 * the boundary follows the circle under refinement (PolarManifold on the
 * boundary faces, straight faces elsewhere so that the interface stays
 * straight).
 *
 * Ids: material_id 1 / 2 by the side of the interface (material 1 holds A);
 * boundary_id 1 on the upper wall half (y > 0, u = +V/2) and 2 on the lower
 * one (y < 0, u = -V/2).
 */

#include <deal.II/grid/tria.h>

#include <shearzone/geometry/split_cylinder.h>

namespace shearzone::continuum
{
  /// Boundary id of the wall half y > 0.
  constexpr dealii::types::boundary_id upper_wall_id = 1;
  /// Boundary id of the wall half y < 0.
  constexpr dealii::types::boundary_id lower_wall_id = 2;
  /// Manifold id of the circular boundary.
  constexpr dealii::types::manifold_id circle_manifold_id = 1;

  /**
   * Fill @p tria (empty; may be a parallel::distributed::Triangulation) with
   * the coarse mesh. The mesh is generated on the first process of the
   * triangulation's communicator and broadcast, so every process holds the
   * same coarse mesh.
   * @param cell_size target coarse cell size, in units of R
   * @param subdivided_triangles generate triangles and split each into
   *   three quadrilaterals (gmsh's all-quad subdivision) instead of
   *   recombining a frontal triangulation into quadrilaterals: the cells
   *   of one triangle are turned by 120 degrees against each other
   */
  void make_split_cylinder_mesh(dealii::Triangulation<2> &tria,
                                const geometry::SplitCylinder &geometry,
                                double cell_size,
                                bool subdivided_triangles = false);

  /// The smallest active cell's diameter / sqrt 2 over all processes
  /// (the side of a square cell).
  double min_cell_size(const dealii::Triangulation<2> &tria);

  /// Convert a deal.II point.
  inline geometry::Point2 to_point2(const dealii::Point<2> &p)
  {
    return {{p[0], p[1]}};
  }
} // namespace shearzone::continuum
