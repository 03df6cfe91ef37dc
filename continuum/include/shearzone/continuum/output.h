#pragma once
/**
 * @file output.h
 * Files of an output directory: VTU/PVTU fields, the cell table behind the
 * PNG, the solution sampled on a regular grid, atomic text files, and the
 * staging of the whole directory.
 */

#include <shearzone/common/files.h>
#include <shearzone/continuum/field.h>
#include <shearzone/continuum/solver.h>

#include <string>
#include <vector>

namespace shearzone::continuum
{
  /**
   * VTU pieces and a PVTU record: u, shear rate, material, friction per
   * cell, refinement level and MPI rank.
   */
  void write_fields(const AntiplaneSolver &solver, const std::string &dir);

  /**
   * cells.csv: the four vertices, the shear rate |grad u| at the centre
   * and the material of every active cell (gathered on process 0), for
   * the PNG; lengths times @p length_scale and rates times @p rate_scale
   * (a field in units of R and V: R and V / R, for the file's m and 1/s).
   */
  void write_cell_table(const ScalarField &u, const std::string &dir,
                        double length_scale = 1., double rate_scale = 1.);

  /// The solution at one point of the sampled grid.
  struct GridSample
  {
    /// the point (m)
    double x = 0., y = 0.;
    /// in the disk and in a cell of the (discrete) domain; the values
    /// below are 0 where not
    bool valid = false;
    /// the velocity u (m/s)
    double u = 0.;
    /// |grad u| (1/s)
    double shear_rate = 0.;
    /// the cell's material id (1 or 2), 0 where not valid
    unsigned int material = 0;
  };

  /**
   * The solution at the n x n points x_i = -R + 2 R i / (n - 1), y_j the
   * same, of the square [-R, R]^2, in the order j n + i (x fastest), for
   * n >= 2. A point is valid if it lies in the disk (r <= R to round-off)
   * and in a cell of the mesh as the mapping shapes it (to 1e-6 of the
   * cell's size, deal.II's RemotePointEvaluation); the points of the disk
   * between the circle and the polygonal boundary faces are not. At a
   * point in several cells (on a face or a vertex) u and grad u are
   * averaged over them and the material is the smaller id (1 on the
   * interface). Collective over the triangulation's processes; the
   * samples are returned on process 0, the others get an empty vector.
   */
  std::vector<GridSample> sample_on_grid(const ScalarField &u,
                                         unsigned int n);

  /**
   * grid.csv: sample_on_grid(u, n) scaled by the radius R and the
   * wall speed V (@p wall_speed, in the field's units), one row per point: x_over_R, y_over_R, u_over_V,
   * shear_rate_R_over_V, material, valid. Collective; written by process
   * 0. Returns the number of valid points (on process 0; 0 elsewhere).
   */
  std::size_t write_grid_table(const ScalarField &u,
                               double wall_speed,
                               unsigned int n,
                               const std::string &dir);

  /**
   * Draw shear_rate.png from cells.csv and summary.json with the project's
   * plotting script (matplotlib). Returns false, with a warning printed, if
   * Python or matplotlib is unavailable.
   */
  bool draw_shear_rate_image(const std::string &dir);

} // namespace shearzone::continuum
