#pragma once
/**
 * @file io.h
 * Files of a DEM run: HDF5 snapshots with an XDMF index for ParaView, the
 * checked checkpoint file, and the export to LAMMPS.
 */

#include <shearzone/particles/coarse_grain.h>
#include <shearzone/particles/engine.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace shearzone::particles
{
  /// A checkpoint could not be read: missing, corrupt or of another run.
  class CheckpointError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * Write the spheres of @p engine to the HDF5 file @p file (written as
   * FILE.tmp, then renamed): float64 datasets position, velocity,
   * angular_velocity (N x 3, m, m/s, 1/s), force (N x 3, N), radius (N,
   * m); int64 datasets id, material, group (N, 1); each with a string
   * attribute "units". File attributes time (s) and box_and_offset (L_x,
   * L_y, L_z, Lees-Edwards offset; m). Throws OutputError.
   */
  void write_snapshot(const Engine &engine, const std::string &file);

  /// One entry of the XDMF time series: HDF5 file name and time (s).
  struct SnapshotRecord
  {
    /// file name relative to the XDMF file
    std::string file;
    /// simulated time (s)
    double time;
    /// number of spheres
    std::size_t n;
  };

  /// Write the XDMF index of @p snapshots to @p file atomically.
  void write_xdmf(const std::vector<SnapshotRecord> &snapshots,
                  const std::string &file);

  /**
   * The snapshots snapshot_NNNNNNNNN.h5 of @p dir with a step below
   * @p before_step, in the order of their steps, each with the time and
   * sphere count read from it (those of a run interrupted after them).
   * Files of later steps and unreadable ones are removed from @p dir
   * (@p remove_later). A missing @p dir gives none.
   */
  std::vector<SnapshotRecord> earlier_snapshots(const std::string &dir,
                                                std::uint64_t before_step,
                                                bool remove_later = true);

  /**
   * A CSV time series written as the run goes: open() writes the text so
   * far (the header, or a checkpoint's series), append() adds a row; each
   * is flushed, so that an interrupted run leaves the rows up to then.
   * Throws OutputError.
   */
  class SeriesFile
  {
  public:
    SeriesFile() = default;
    SeriesFile(const SeriesFile &) = delete;
    SeriesFile &operator=(const SeriesFile &) = delete;
    ~SeriesFile();
    /// Create (truncate) @p file and write @p text.
    void open(const std::string &file, const std::string &text);
    /// Append @p row (newline included) and flush.
    void append(const std::string &row);
    /// Flush, fsync and close.
    void close();

  private:
    std::FILE *out = nullptr;
    std::string name;
  };

  /// A named field on a grid, for write_grid_fields().
  struct GridField
  {
    /// dataset and attribute name
    std::string name;
    /// values; invalid nodes are written as NaN
    Grid2 grid;
  };

  /// The fields of one time block of an averaging window, for
  /// write_grid_fields().
  struct GridBlock
  {
    /// snapshots averaged in the block
    std::uint64_t snapshots = 0;
    /// its fields (every block the same names, in the same order)
    std::vector<GridField> fields;
  };

  /**
   * Write coarse-grained fields on one node grid to the HDF5 file
   * @p dir/@p stem.h5 (float64 datasets ny x nx with units "1": the
   * fields are dimensionless ratios; NaN where a field is invalid;
   * attributes origin_xy and spacing, scaled by 1 / @p unit; float64
   * datasets x (nx) and y (ny), the node coordinates scaled alike, so
   * that value [j][i] lies at (x[i], y[j]); a string attribute layout
   * saying so) and the XDMF file
   * @p dir/@p stem.xdmf (a 2DCoRectMesh) so that ParaView opens them;
   * both atomically.
   *
   * With @p blocks, also the group blocks/: for each field name of the
   * blocks a float64 dataset blocks/NAME of blocks x ny x nx (block b's
   * field at [b], NaN where invalid in that block) and the int64 dataset
   * blocks/snapshots (blocks). The XDMF file shows only @p fields.
   *
   * Throws OutputError, std::invalid_argument if the grids or the blocks'
   * field names differ.
   */
  void write_grid_fields(const std::vector<GridField> &fields,
                         const std::string &dir, const std::string &stem,
                         double unit,
                         const std::vector<GridBlock> &blocks = {});

  /**
   * Write a checkpoint: magic "SZDEMCP1", format version, number of
   * spheres, parameter hash, the engine state and @p driver_state (the
   * time series so far), and a FNV-1a 64 checksum of everything before it;
   * atomically (FILE.tmp, fsync, rename).
   */
  void write_checkpoint(const Engine &engine, std::uint64_t parameter_hash,
                        const std::string &driver_state,
                        const std::string &file);

  /**
   * Read a checkpoint into @p engine (constructed from the same parameters)
   * and return the driver state. Throws CheckpointError naming what is
   * wrong (magic, version, size, parameter hash, checksum) and the fix.
   */
  std::string read_checkpoint(Engine &engine, std::uint64_t parameter_hash,
                              const std::string &file);

  /**
   * Write @p dir/system.data (atom_style sphere: ids, types = material + 1,
   * diameters, densities, positions, velocities and angular velocities;
   * triclinic tilt xy = Lees-Edwards offset) and @p dir/in.lammps
   * (pair gran/hooke/history with the same k_n, k_t, gamma_n, gamma_t, mu;
   * fix nve/sphere; fix deform for the shear; the same time step and skin),
   * running @p steps steps and dumping id, x, v, omega, f every
   * @p dump_interval steps (0: only the last) to dump.txt with 17 digits.
   * Throws InputError for what LAMMPS's gran/hooke/history cannot express
   * (Hertz with restitution damping, per-pair restitution, several
   * frictions, walls).
   */
  void write_lammps(const Engine &engine, const std::string &dir,
                    std::uint64_t steps, std::uint64_t dump_interval = 0);
} // namespace shearzone::particles
