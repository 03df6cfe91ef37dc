#pragma once
/**
 * @file output.h
 * Files of an output directory: VTU/PVTU fields, the cell table behind the
 * PNG, atomic text files, and the staging of the whole directory.
 */

#include <shearzone/common/files.h>
#include <shearzone/continuum/solver.h>

#include <string>

namespace shearzone::continuum
{
  /**
   * VTU pieces and a PVTU record: u, shear rate, material, friction per
   * cell, refinement level and MPI rank.
   */
  void write_fields(const AntiplaneSolver &solver, const std::string &dir);

  /**
   * cells.csv: the four vertices, the shear rate at the centre and the
   * material of every active cell (gathered on process 0), for the PNG.
   */
  void write_cell_table(const AntiplaneSolver &solver, const std::string &dir);

  /**
   * Draw shear_rate.png from cells.csv and summary.json with the project's
   * plotting script (matplotlib). Returns false, with a warning printed, if
   * Python or matplotlib is unavailable.
   */
  bool draw_shear_rate_image(const std::string &dir);

} // namespace shearzone::continuum
