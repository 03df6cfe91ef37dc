#pragma once
/**
 * @file parameters.h
 * Parameters of `shearzone dem FILE.prm` (deal.II parameter file). Every
 * group declares, parses and checks its own subsection; units are SI and
 * stated in every entry's documentation (`shearzone dem --help`).
 */

#include <deal.II/base/parameter_handler.h>

#include <shearzone/particles/contact.h>

#include <cstdint>
#include <string>
#include <vector>

namespace shearzone::particles
{
  /// subsection Particles
  struct ParticleParameters
  {
    /// number of free spheres
    unsigned int number = 2000;
    /// smallest radius r_min (m)
    double min_radius = 5e-4;
    /// r_max / r_min (radii uniform in [r_min, ratio r_min])
    double radius_ratio = 1.3;
    /// density of the grains (kg/m^3)
    double density = 2500.;
    /// seed of the radii and initial positions
    std::uint64_t seed = 1;
    /// material of each sphere: "single" (material 0) or "halves" (material
    /// 0 below y = L_y / 2, material 1 above)
    std::string materials = "single";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Contact: the contact law (contact.h)
  struct ContactSection
  {
    /// the law
    ContactParameters law;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check(unsigned int n_materials) const;
  };

  /// subsection Box
  struct BoxParameters
  {
    /// volume fraction of the random initial placement (dimensionless)
    double initial_volume_fraction = 0.3;
    /// L_x : L_y : L_z (dimensionless)
    std::vector<double> aspect{1., 1., 1.};
    /// shear rate gamma_dot (1/s): Lees-Edwards images without walls,
    /// wall velocities +-gamma_dot L_y / 2 with walls
    double shear_rate = 0.;
    /// "none" (periodic in every direction), "rough y" (walls of frozen
    /// spheres at y = 0 and y = L_y, periodic in x and z) or "split
    /// cylinder" (a cylinder along z, periodic in z, its wall of frozen
    /// spheres in two halves moving along z; subsection Split cylinder)
    std::string walls = "none";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Pressure control
  struct PressureParameters
  {
    /// target normal stress sigma_yy (Pa); 0 switches the servo off
    double pressure = 0.;
    /// box servo: dL_y/dt = rate L_y (sigma_yy - p)/p (1/s)
    double servo_rate = 10.;
    /// wall servo: wall velocity = scale (sigma - p)/p (m/s)
    double servo_velocity = 0.01;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Run
  struct RunControl
  {
    /// time step (s); 0 chooses one fiftieth of the contact duration
    double time_step = 0.;
    /// simulated time to reach (s)
    double end_time = 0.01;
    /// neighbour skin in units of r_min
    double skin = 0.2;
    /// largest initial overlap, fraction of the smaller radius
    double overlap_limit = 0.05;
    /// OpenMP threads; 0 keeps the OpenMP default
    unsigned int threads = 0;
    /// the engine of the steps: "native" (this code) or "lammps" (a deck
    /// written into the output directory and run by LAMMPS, its dumps
    /// analysed as a native run's; the split cylinder only)
    std::string engine = "native";
    /// MPI processes of a LAMMPS run (mpirun -np N; 1: no mpirun)
    unsigned int processes = 1;
    /// the LAMMPS executable with its options; "none" writes the deck
    /// only, for a run elsewhere and `shearzone dem --import-lammps`
    std::string lammps_command = "lmp";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Output
  struct OutputParameters
  {
    /// output directory
    std::string directory = "output/dem";
    /// steps between rows of the time series
    unsigned int sample_interval = 100;
    /// steps between HDF5 snapshots; 0 writes the first and last only
    unsigned int snapshot_interval = 0;
    /// steps between checkpoints; 0 writes none
    unsigned int checkpoint_interval = 0;
    /// checkpoint file; empty: DIRECTORY.checkpoint
    std::string checkpoint_file;
    /// restart from this checkpoint (empty: a fresh start)
    std::string restart_file;
    /// seconds of wall time between progress lines
    double progress_interval = 10.;
    /// also write lammps/ (data file and input script of the start state)
    bool lammps_export = false;

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// subsection Split cylinder (Box/Walls = split cylinder)
  struct SplitCylinderParameters
  {
    /// axial length L of the periodic cylinder (m)
    double length = 0.01;
    /// interface angle alpha (degrees), as in the continuum geometry
    double interface_angle = 30.;
    /// interface offset c as a fraction of the radius
    double interface_offset = 0.;
    /// relative axial speed V of the wall halves (m/s); 0: from the target
    /// inertial number
    double wall_speed = 0.;
    /// target inertial number of the zone: V = 10 I sqrt(p / rho) (a zone
    /// of about 10 grain diameters)
    double target_inertial_number = 1e-2;
    /// wall displacement before averaging, in mean grain diameters
    double transient_displacement = 10.;
    /// wall displacement averaged over, in mean grain diameters
    double averaging_displacement = 20.;
    /// steps between coarse-graining samples
    unsigned int sample_interval = 200;
    /// kernel width w and grid spacing, in mean grain diameters
    double kernel_width = 1., grid_spacing = 0.5;
    /// independent time blocks for the error bars
    unsigned int blocks = 4;
    /// the state at the end of the compression: read if the file exists,
    /// else written there (empty: neither)
    std::string compressed_state;
    /// the wall: "random" (radii from the spheres' distribution, centres
    /// jittered radially by +-r_min/2) or "lattice" (equal spheres of
    /// radius r_max on the same staggered rings, no jitter)
    std::string wall_roughness = "random";
    /// "first material": every sphere compressed as material 0, the
    /// materials set by the side of the interface when the shear starts;
    /// "own materials": set by the side of the interface at the placement,
    /// compressed with their own frictions and kept
    std::string preparation = "first material";

    static void declare(dealii::ParameterHandler &prm);
    void parse(dealii::ParameterHandler &prm);
    void check() const;
  };

  /// All parameters of a DEM run.
  struct DemParameters
  {
    /// subsection Particles
    ParticleParameters particles;
    /// subsection Contact
    ContactSection contact;
    /// subsection Box
    BoxParameters box;
    /// subsection Pressure control
    PressureParameters pressure;
    /// subsection Run
    RunControl run;
    /// subsection Output
    OutputParameters output;
    /// subsection Split cylinder
    SplitCylinderParameters cylinder;

    /// Declare every subsection.
    static void declare(dealii::ParameterHandler &prm);
    /// Parse and check; throws InputError.
    void parse(dealii::ParameterHandler &prm);
    /// Check the combinations of the subsections.
    void check() const;

    /**
     * Hash (FNV-1a, 64 bits) of the parameters that determine the
     * trajectory (all but Run/End time, Run/Threads and Output), stored in
     * checkpoints so that a restart with other physics is refused.
     */
    std::uint64_t physics_hash() const;

    /**
     * The same for the split cylinder's compression alone: without the
     * entries that act only after it (interface, wall speed, transient,
     * averaging, coarse-graining), so that runs differing only in those
     * share one compressed state (`Split cylinder/Compressed state`).
     */
    std::uint64_t compression_hash() const;

  private:
    std::uint64_t hash(bool with_shear) const;
  };

  /**
   * Read a parameter file (or, if @p is_text, parameter text) into
   * DemParameters. Throws InputError naming the line, the entry
   * and the fix for a malformed file or an unknown entry.
   */
  DemParameters read_parameters(const std::string &file_or_text,
                                bool is_text = false,
                                std::string *complete = nullptr,
                                const std::vector<std::string> &overrides = {});
} // namespace shearzone::particles
