#pragma once
/**
 * @file lammps.h
 * LAMMPS as the engine of the split cylinder (`Run/Engine = lammps`): the
 * contact law as `pair_style granular` coefficients per type pair, the
 * deck (data file and input script) of a split-cylinder run, the launch
 * of LAMMPS under mpirun, and the reading of its dumps, prints and log
 * (particles/README.md, "LAMMPS as the engine").
 */

#include <shearzone/common/process.h>
#include <shearzone/particles/contact.h>

#include <cstdint>
#include <fstream>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace shearzone::particles
{
  class Engine;
  struct DemParameters;
  struct CylinderFrame;

  /**
   * LAMMPS's damping coefficient alpha of `damping tsuji` for the
   * coefficient @p e given in `pair_coeff` (its polynomial fit of Tsuji's
   * alpha(e), evaluated as pair granular evaluates it).
   */
  double lammps_tsuji_alpha(double e);

  /**
   * The coefficient to give `damping tsuji` so that LAMMPS's alpha equals
   * @p alpha (to the last bits): bisection on lammps_tsuji_alpha(), which
   * falls monotonically over [0, 1.1]. With it the normal dashpot c_n =
   * alpha sqrt(m* k) is the native one: linear alpha = 2 beta(e), Hertz
   * alpha(e) of Tsuji's exact collision. Throws InputError if @p alpha is
   * outside the fit's range (restitution below about 0.075 for the linear
   * law).
   */
  double lammps_tsuji_coefficient(double alpha);

  /**
   * The `pair_coeff I J ...` lines of `pair_style granular` for the contact
   * model @p model, one per type pair I <= J of @p n_types types (type =
   * material + 1): the normal law (hooke k_n or hertz k_n), its dashpot
   * (restitution: tsuji with lammps_tsuji_coefficient(); constant rate:
   * mass_velocity for linear, viscoelastic for Hertz, both c_n = m*
   * gamma_n (times sqrt(R* delta) for Hertz)), the tangential spring
   * (linear_history k_t, or mindlin k_t for Hertz: k_t sqrt(R* delta)),
   * c_t / c_n, and the pair's mixed friction from the model's table.
   */
  std::string granular_pair_coefficients(const ContactModel &model,
                                         unsigned int n_types);

  /// The environment of a LAMMPS child: this program is an MPI singleton,
  /// so its Open MPI and PMIx variables are removed (a launcher that
  /// finds them takes itself for a child of this job); root is allowed;
  /// one OpenMP thread per process; run in @p dir.
  ProcessOptions lammps_process_options(const std::string &dir);

  /**
   * The command line of a LAMMPS run of @p input with log @p log: the
   * words of @p command (e.g. "lmp", "lmp -sf omp") after `mpirun -np
   * N` when @p processes > 1 (`mpirun --allow-run-as-root` is allowed
   * by the environment), without it for one process.
   */
  std::vector<std::string> lammps_command_line(const std::string &command,
                                               unsigned int processes,
                                               const std::string &input,
                                               const std::string &log);

  /// A LAMMPS run of run_lammps(): its command line (also as one line
  /// for messages) and the process's result.
  struct LammpsRun
  {
    std::vector<std::string> argv;
    std::string line;
    ProcessResult result;
  };

  /**
   * Run LAMMPS (lammps_command_line()) in @p dir on @p input with the log
   * @p log (relative to @p dir), its screen output in @p screen (a path);
   * the environment of lammps_process_options(). Returns the run (check
   * its result, then explain_lammps_failure() where it failed).
   */
  LammpsRun run_lammps(const std::string &command, unsigned int processes,
                       const std::string &dir, const std::string &input,
                       const std::string &log, const std::string &screen);

  /**
   * Throw the NumericalFailure that explains a failed LAMMPS run in @p
   * dir: without a log @p log, LAMMPS did not start (the message names
   * the command line, the exit status, @p screen and the fix @p fix);
   * otherwise the log's reason (check_lammps_log() with the deck's last
   * line "shearzone: finished"), or else the exit status. @p what opens
   * the message ("LAMMPS", "Point P: LAMMPS").
   */
  [[noreturn]] void explain_lammps_failure(const LammpsRun &run,
                                           const std::string &dir,
                                           const std::string &log,
                                           const std::string &screen,
                                           const std::string &what,
                                           const std::string &fix);

  /// One frame of a LAMMPS `dump custom` text file.
  struct DumpFrame
  {
    /// ITEM: TIMESTEP
    std::uint64_t step = 0;
    /// ITEM: TIME (s; dump_modify time yes), NaN if absent
    double time = 0.;
    /// the columns by their header name, each of the frame's atoms in
    /// file order
    std::map<std::string, std::vector<double>> columns;
    /// the column @p name; throws NumericalFailure naming the file if
    /// the dump lacks it
    const std::vector<double> &column(const std::string &name) const;
    /// atoms in the frame
    std::size_t size() const;
  };

  /// Reads the frames of a `dump custom` text file one at a time.
  class DumpReader
  {
  public:
    /// Open @p file; throws NumericalFailure if it cannot be read.
    explicit DumpReader(const std::string &file);
    /// The next frame into @p frame; false at the end of the file. A
    /// truncated frame or a value that is not a finite number throws
    /// NumericalFailure naming the file and the step.
    bool next(DumpFrame &frame);

  private:
    std::string name;
    std::ifstream in;
  };

  /**
   * Check a LAMMPS log for the failures that leave no usable result: an
   * ERROR line, lost atoms, a non-finite thermo value, or the absence of
   * the line @p finished that the deck prints at its end; throws
   * NumericalFailure quoting the line.
   */
  void check_lammps_log(const std::string &log, const std::string &finished);

  /// The deck's lines "shearzone: KEY k1 v1 k2 v2 ..." in @p log, as the
  /// values of the last line with @p key (empty if there is none).
  std::map<std::string, double> lammps_marker(const std::string &log,
                                              const std::string &key);

  /// Steps, loop time and processes of the LAMMPS runs in @p log (the
  /// "Loop time of T on P procs for N steps" lines, summed).
  struct LammpsLoopTimes
  {
    double seconds = 0.;
    std::uint64_t steps = 0;
    unsigned int processes = 0;
  };
  LammpsLoopTimes lammps_loop_times(const std::string &log);

  /**
   * The commands that set up the split cylinder of @p engine in LAMMPS
   * from `system.data` (cylinder_data_file()): units, atom style, the
   * boundary (fixed in x and y, periodic along the axis), the groups free,
   * wall, wall_up (y > 0) and wall_down, pair granular with
   * granular_pair_coefficients() for @p n_types types, the neighbour skin
   * (checked every step, wall-wall pairs excluded, as the native list),
   * the time step and nve/sphere on the free spheres.
   */
  std::string cylinder_setup_commands(const Engine &engine,
                                      unsigned int n_types);

  /// What the split cylinder's deck was written with, for its import.
  struct CylinderDeck
  {
    /// free spheres (LAMMPS ids 1..n_free), wall spheres after them
    std::size_t n_free = 0, n_total = 0;
    /// steps of the transient and of the averaging window
    std::uint64_t transient_steps = 0, averaging_steps = 0;
  };

  /**
   * The LAMMPS data file (atom_style sphere) of the split cylinder's
   * spheres in @p engine: ids = native id + 1 (the free spheres first,
   * checked), type = material + 1 of @p n_types, diameter, density (the
   * wall spheres' @p grain_density times 1e20, so that a grain-wall
   * contact's effective mass rounds to the grain's, as against the native
   * frozen spheres), positions relative to the axis of @p frame in a box
   * of the native box's cross-section and axial @p length; with
   * @p velocities a Velocities section (velocities, angular velocities).
   */
  std::string cylinder_data_file(const Engine &engine,
                                 const CylinderFrame &frame, double length,
                                 unsigned int n_types, double grain_density,
                                 bool velocities);

  /**
   * Write the deck of a split-cylinder run into @p dir (created):
   * `system.data` (the spheres of @p engine, set up and at rest: ids =
   * native id + 1, type = material + 1, diameter, density (wall spheres
   * 1e20 times denser, so that a grain-wall contact's effective mass is
   * the grain's, as the native frozen spheres'), positions relative to
   * the axis) and `in.lammps` (pair granular per type pair, nve/sphere on
   * the free spheres, the radial servo as fix deform of x and y with
   * remap, the compression's stopping rule as fix halt, the materials
   * set by the side of the interface, the wall halves on fix move
   * linear, the series, the coarse-graining dump, restart files, the
   * final dump), and `shearzone.prm` = @p complete. Throws InputError for
   * what the deck cannot express.
   */
  CylinderDeck write_cylinder_deck(const Engine &engine,
                                   const DemParameters &prm,
                                   const CylinderFrame &frame,
                                   const std::string &dir,
                                   const std::string &complete);

  /// The counts and steps of a written deck (from its header), for an
  /// import; throws InputError if @p dir holds no deck.
  CylinderDeck read_cylinder_deck(const std::string &dir);
  /**
   * The LAMMPS data file (atom_style sphere) of the spheres of @p engine in
   * its periodic box: ids = native id + 1, type = material + 1 of
   * @p n_types, diameter, density, positions; a triclinic box whose tilt
   * xy is the Lees-Edwards offset (wrapped into [-L_x/2, L_x/2]); with
   * @p velocities a Velocities section, each x velocity shifted by
   * @p vx_shift (m/s).
   */
  std::string periodic_data_file(const Engine &engine, unsigned int n_types,
                                 bool velocities, double vx_shift = 0.);

  /// The shear at controlled normal stress of a periodic box in LAMMPS.
  struct PlaneShearDeck
  {
    /// shear rate dv_x/dy (1/s)
    double shear_rate = 0.;
    /// target sigma_yy (Pa)
    double pressure = 0.;
    /// servo rate g (1/s): L_y <- L_y (1 + dt g (sigma_yy - p) / p) each
    /// step, the native box servo
    double servo_rate = 0.;
    /// steps of this segment, and between two rows of its series
    std::uint64_t steps = 0, sample_interval = 1;
    /// shear strain before this segment (its series continues from it)
    double strain_before = 0.;
    /// the x velocity added to every sphere in `system.data`
    /// (periodic_data_file's vx_shift): the kinetic energy is reported
    /// without it
    double frame_velocity = 0.;
    /// the segment continues from the restart file @p restart_in (else it
    /// starts from `system.data`)
    bool continues = false;
    /// file names: this segment's input script, series, the restart file
    /// it reads and the one it writes
    std::string input = "in.lammps", series = "series.txt",
                restart_in = "restart.lammps", restart_out = "restart.lammps";
  };

  /**
   * The input script of one segment of a plane shear (@p deck) of the
   * spheres of @p engine (the contact law, time step and skin; its state
   * in `system.data`, periodic_data_file()): pair granular per type pair
   * (the native law under `Tangential convention = pair granular`),
   * nve/sphere, the Lees-Edwards shear and the normal-stress servo as one
   * `fix deform` (xy erate, y from the servo, remap v: the velocities of
   * spheres crossing the y boundaries shifted by the shear), the stress
   * from `compute pressure` with the streaming profile removed
   * (temp/deform), a series row every sample_interval steps (time, strain,
   * the six stress components in Pa, compression positive, volume
   * fraction, contacts per sphere, L_y, the kinetic energy, its part
   * without the streaming profile, the rotational energy), the restart file restart_out written at
   * the end (through a rename, so that an interrupted segment leaves the
   * last one whole) and the line "shearzone: finished".
   */
  std::string plane_shear_script(const Engine &engine,
                                 const PlaneShearDeck &deck);

  /// One row of a plane-shear segment's series.
  struct PlaneShearRow
  {
    /// LAMMPS's time (s; it starts again at 0 in a segment read from a
    /// restart file) and the shear strain
    double time = 0., strain = 0.;
    /// sigma_xx, sigma_yy, sigma_zz, sigma_xy, sigma_xz, sigma_yz (Pa,
    /// compression positive, as Measurement's stresses)
    std::array<double, 6> stress{};
    /// volume fraction, contacts per sphere, L_y (m)
    double volume_fraction = 0., coordination = 0., ly = 0.;
    /// kinetic energy, its part without the streaming profile, rotational
    /// energy (J)
    double kinetic_energy = 0., fluctuating_kinetic_energy = 0.,
           rotational_energy = 0.;
  };

  /// The rows of a series written by plane_shear_script(); throws
  /// NumericalFailure naming the file for a row that is not finite or
  /// incomplete.
  std::vector<PlaneShearRow> read_plane_shear_series(const std::string &file);
} // namespace shearzone::particles
