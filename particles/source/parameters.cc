#include <deal.II/base/exceptions.h>

#include <shearzone/common/hash.h>
#include <shearzone/common/parameters.h>
#include <shearzone/particles/parameters.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace shearzone::particles
{
  using dealii::ParameterHandler;
  using dealii::Patterns::Anything;
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::List;
  using dealii::Patterns::Selection;
  using dealii::Patterns::Selection;

  namespace
  {
    /// Throw InputError unless @p ok, naming section/entry, value, range, fix.
    void require(const bool ok, const std::string &section,
                 const std::string &entry, const double value,
                 const std::string &allowed)
    {
      require_parameter(ok, section, entry, value, allowed);
    }

    std::vector<double> doubles(const std::string &text,
                                const std::string &section,
                                const std::string &entry)
    {
      return parse_number_list(text, section, entry);
    }
  } // namespace

  void ParticleParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Particles");
    prm.declare_entry("Number", "2000", Integer(1),
                      "Number of free spheres (dimensionless), >= 1.");
    prm.declare_entry("Minimum radius", "5e-4", Double(),
                      "Smallest radius r_min (m), > 0.");
    prm.declare_entry("Radius ratio", "1.3", Double(),
                      "r_max / r_min (dimensionless), >= 1: radii uniform "
                      "in [r_min, ratio r_min] (1.3 is the paper's).");
    prm.declare_entry("Density", "2500", Double(),
                      "Density of the grain material (kg/m^3), > 0.");
    prm.declare_entry("Seed", "1", Integer(0),
                      "Seed of the radii and the initial positions "
                      "(dimensionless), >= 0.");
    prm.declare_entry("Materials", "single", Selection("single|halves"),
                      "single: every sphere is material 0; halves: "
                      "material 0 below y = L_y/2, material 1 above.");
    prm.leave_subsection();
  }

  void ParticleParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Particles");
    number = prm.get_integer("Number");
    min_radius = prm.get_double("Minimum radius");
    radius_ratio = prm.get_double("Radius ratio");
    density = prm.get_double("Density");
    seed = prm.get_integer("Seed");
    materials = prm.get("Materials");
    prm.leave_subsection();
  }

  void ParticleParameters::check() const
  {
    require(min_radius > 0., "Particles", "Minimum radius", min_radius,
            "be > 0 (m)");
    require(radius_ratio >= 1. && radius_ratio <= 3., "Particles",
            "Radius ratio", radius_ratio, "lie in [1, 3]");
    require(density > 0., "Particles", "Density", density,
            "be > 0 (kg/m^3)");
  }

  void ContactSection::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    prm.declare_entry("Normal law", "linear", Selection("linear|hertz"),
                      "linear: F_n = k_n delta (LAMMPS gran/hooke); hertz: "
                      "F_n = k_n sqrt(R* delta) delta (LAMMPS gran/hertz).");
    prm.declare_entry("Normal stiffness", "2e5", Double(),
                      "k_n: N/m for the linear law, Pa for Hertz (= 4 E*/3), "
                      "> 0. The stiffness number kappa = k_n/(p d) should be "
                      ">= 1e4 for rigid-grain behaviour.");
    prm.declare_entry("Tangential stiffness ratio", "0.285714285714286",
                      Double(),
                      "k_t / k_n (dimensionless), >= 0 (LAMMPS default 2/7); "
                      "for Hertz k_t = ratio k_n sqrt(R* delta).");
    prm.declare_entry("Damping", "restitution",
                      Selection("restitution|constant rate"),
                      "restitution: the normal dashpot gives every pair the "
                      "restitution coefficient below; constant rate: c_n = "
                      "m* gamma_n with the rate below (LAMMPS convention).");
    prm.declare_entry("Restitution coefficient", "0.5", Double(),
                      "Normal restitution coefficient e (dimensionless), "
                      "0 < e <= 1 (Damping = restitution).");
    prm.declare_entry("Normal damping rate", "0", Double(),
                      "gamma_n (1/s), >= 0 (Damping = constant rate).");
    prm.declare_entry("Tangential damping ratio", "0.5", Double(),
                      "c_t / c_n (dimensionless), >= 0 (LAMMPS default 0.5).");
    prm.declare_entry("Friction", "0.5", List(Double(0.)),
                      "Microscopic friction mu of each material "
                      "(dimensionless, >= 0), comma separated: material 0, "
                      "material 1, ...");
    prm.declare_entry("Friction mixing", "minimum",
                      Selection("minimum|arithmetic mean|geometric mean|maximum"),
                      "Friction of a contact between two materials: "
                      "min(mu_a, mu_b), (mu_a + mu_b)/2, sqrt(mu_a mu_b) or "
                      "max(mu_a, mu_b).");
    prm.declare_entry(
      "Tangential convention", "gran/hooke/history",
      Selection("gran/hooke/history|pair granular"),
      "Kinematics of the tangential spring. gran/hooke/history (LAMMPS "
      "pair gran/hooke/history): the history incremented by v_t dt, then "
      "projected on the tangent plane; the tangential force acts at the "
      "distance R from each centre. pair granular (LAMMPS pair granular, "
      "the law of Run/Engine = lammps): the history rotated onto the "
      "tangent plane at its length, then incremented; the force acts at "
      "the contact point, R - delta/2 from each centre. The two differ by "
      "delta/2R in every frictional torque.");
    prm.leave_subsection();
  }

  void ContactSection::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    law.normal_law =
      prm.get("Normal law") == "hertz" ? NormalLaw::hertz : NormalLaw::linear;
    law.normal_stiffness = prm.get_double("Normal stiffness");
    law.tangential_stiffness_ratio =
      prm.get_double("Tangential stiffness ratio");
    law.damping = prm.get("Damping") == "restitution" ?
                    DampingMode::restitution :
                    DampingMode::constant_rate;
    law.restitution = prm.get_double("Restitution coefficient");
    law.normal_damping_rate = prm.get_double("Normal damping rate");
    law.tangential_damping_ratio = prm.get_double("Tangential damping ratio");
    law.friction = doubles(prm.get("Friction"), "Contact", "Friction");
    const std::string mix = prm.get("Friction mixing");
    law.mixing = mix == "minimum"         ? FrictionMixing::minimum :
                 mix == "arithmetic mean" ? FrictionMixing::arithmetic_mean :
                 mix == "maximum"         ? FrictionMixing::maximum :
                                            FrictionMixing::geometric_mean;
    law.tangential_convention =
      prm.get("Tangential convention") == "pair granular" ?
        TangentialConvention::pair_granular :
        TangentialConvention::gran_hooke_history;
    prm.leave_subsection();
  }

  void ContactSection::check(const unsigned int n_materials) const
  {
    require(law.normal_stiffness > 0., "Contact", "Normal stiffness",
            law.normal_stiffness, "be > 0 (N/m or Pa)");
    require(law.tangential_stiffness_ratio >= 0., "Contact",
            "Tangential stiffness ratio", law.tangential_stiffness_ratio,
            "be >= 0");
    require(law.restitution > 0. && law.restitution <= 1., "Contact",
            "Restitution coefficient", law.restitution, "lie in (0, 1]");
    require(law.normal_damping_rate >= 0., "Contact", "Normal damping rate",
            law.normal_damping_rate, "be >= 0 (1/s)");
    require(law.tangential_damping_ratio >= 0., "Contact",
            "Tangential damping ratio", law.tangential_damping_ratio,
            "be >= 0");
    if (law.friction.size() != n_materials)
      throw InputError("Parameter 'Friction' in subsection 'Contact' lists " +
                       std::to_string(law.friction.size()) +
                       " values but the scene has " +
                       std::to_string(n_materials) +
                       " materials (Particles/Materials). Fix: one value "
                       "per material, e.g. 'set Friction = 0, 0.5'.");
    for (const double m : law.friction)
      require(m >= 0., "Contact", "Friction", m, "be >= 0");
  }

  void BoxParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Box");
    prm.declare_entry("Initial volume fraction", "0.3", Double(),
                      "Volume fraction of the random initial placement "
                      "(dimensionless), in (0, 0.35]; denser states are "
                      "reached with Pressure control.");
    prm.declare_entry("Aspect ratio", "1, 1, 1", Anything(),
                      "L_x : L_y : L_z (dimensionless), three positive "
                      "numbers; the size follows from the number of "
                      "spheres and the volume fraction.");
    prm.declare_entry("Shear rate", "0", Double(),
                      "gamma_dot (1/s): without walls, Lees-Edwards images "
                      "(flow x, gradient y); with walls, wall velocities "
                      "+-gamma_dot L_y/2 along x. 0: no shear.");
    prm.declare_entry("Walls", "none", Selection("none|rough y|split cylinder"),
                      "none: periodic in x, y, z; rough y: walls of frozen "
                      "spheres at y = 0 and y = L_y (periodic in x and z), "
                      "the force on each recorded; split cylinder: a "
                      "cylinder along z (periodic in z) whose wall of "
                      "frozen spheres moves in two halves along z "
                      "(subsection Split cylinder; Aspect ratio unused).");
    prm.leave_subsection();
  }

  void BoxParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Box");
    initial_volume_fraction = prm.get_double("Initial volume fraction");
    aspect = doubles(prm.get("Aspect ratio"), "Box", "Aspect ratio");
    shear_rate = prm.get_double("Shear rate");
    walls = prm.get("Walls");
    prm.leave_subsection();
  }

  void BoxParameters::check() const
  {
    require(initial_volume_fraction > 0. && initial_volume_fraction <= 0.35,
            "Box", "Initial volume fraction", initial_volume_fraction,
            "lie in (0, 0.35] (random placement cannot go denser; reach "
            "denser states with 'Pressure control')");
    if (aspect.size() != 3)
      throw InputError("Parameter 'Aspect ratio' in subsection 'Box' needs "
                       "three numbers L_x : L_y : L_z. Fix: 'set Aspect "
                       "ratio = 1, 1, 1'.");
    for (const double a : aspect)
      require(a > 0., "Box", "Aspect ratio", a, "hold positive numbers");
    require(std::isfinite(shear_rate), "Box", "Shear rate", shear_rate,
            "be finite (1/s)");
  }

  void PressureParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Pressure control");
    prm.declare_entry("Pressure", "0", Double(),
                      "Target normal stress sigma_yy p (Pa), >= 0; 0 "
                      "switches the servo off (constant volume).");
    prm.declare_entry("Servo rate", "10", Double(),
                      "Without walls: dL_y/dt = rate L_y (sigma_yy - p)/p "
                      "(1/s), > 0.");
    prm.declare_entry("Servo velocity", "0.01", Double(),
                      "With walls: velocity of the upper wall along y = "
                      "scale (sigma - p)/p (m/s), > 0.");
    prm.leave_subsection();
  }

  void PressureParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Pressure control");
    pressure = prm.get_double("Pressure");
    servo_rate = prm.get_double("Servo rate");
    servo_velocity = prm.get_double("Servo velocity");
    prm.leave_subsection();
  }

  void PressureParameters::check() const
  {
    require(pressure >= 0., "Pressure control", "Pressure", pressure,
            "be >= 0 (Pa)");
    require(servo_rate > 0., "Pressure control", "Servo rate", servo_rate,
            "be > 0 (1/s)");
    require(servo_velocity > 0., "Pressure control", "Servo velocity",
            servo_velocity, "be > 0 (m/s)");
  }

  void RunControl::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Run");
    prm.declare_entry("Time step", "0", Double(),
                      "Time step dt (s), >= 0; 0 chooses t_c/50 with t_c the "
                      "contact duration of the lightest pair. A step above "
                      "t_c/10 is refused.");
    prm.declare_entry("End time", "0.01", Double(),
                      "Simulated time at which the run ends (s), > 0.");
    prm.declare_entry("Skin", "0.2", Double(),
                      "Verlet-list skin in units of r_min (dimensionless), "
                      "> 0.");
    prm.declare_entry("Maximum initial overlap", "0.05", Double(),
                      "Largest overlap allowed at the start, as a fraction "
                      "of the smaller radius of a pair (dimensionless), in "
                      "(0, 0.5).");
    prm.declare_entry("Threads", "0", Integer(0),
                      "OpenMP threads (dimensionless); 0 keeps the OpenMP "
                      "default (OMP_NUM_THREADS). The trajectory does not "
                      "depend on it.");
    prm.declare_entry("Engine", "native", Selection("native|lammps"),
                      "The engine of the steps: native (this code) or lammps "
                      "(the split cylinder only: a deck, data file and input "
                      "script, written into DIRECTORY/lammps, run by LAMMPS "
                      "with pair granular, and its dumps analysed as a native "
                      "run's; particles/README.md, \"LAMMPS as the engine\").");
    prm.declare_entry("Processes", "1", Integer(1),
                      "MPI processes of a LAMMPS run (mpirun -np N; 1 runs "
                      "LAMMPS without mpirun), >= 1.");
    prm.declare_entry("LAMMPS command", "lmp", Anything(),
                      "The LAMMPS executable with any options (words "
                      "separated by spaces, e.g. 'lmp -sf omp'); none: write "
                      "the deck only, to be run elsewhere and analysed with "
                      "`shearzone dem --import-lammps DIR/lammps`.");
    prm.leave_subsection();
  }

  void RunControl::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Run");
    time_step = prm.get_double("Time step");
    end_time = prm.get_double("End time");
    skin = prm.get_double("Skin");
    overlap_limit = prm.get_double("Maximum initial overlap");
    threads = prm.get_integer("Threads");
    engine = prm.get("Engine");
    processes = prm.get_integer("Processes");
    lammps_command = prm.get("LAMMPS command");
    prm.leave_subsection();
  }

  void RunControl::check() const
  {
    require(time_step >= 0., "Run", "Time step", time_step, "be >= 0 (s)");
    require(end_time > 0., "Run", "End time", end_time, "be > 0 (s)");
    require(skin > 0. && skin <= 2., "Run", "Skin", skin,
            "lie in (0, 2] (units of r_min)");
    require(overlap_limit > 0. && overlap_limit < 0.5, "Run",
            "Maximum initial overlap", overlap_limit, "lie in (0, 0.5)");
    if (engine == "lammps" &&
        lammps_command.find_first_not_of(" \t") == std::string::npos)
      throw InputError("'LAMMPS command' in subsection 'Run' is empty. Fix: "
                       "the LAMMPS executable (default lmp), or none for the "
                       "deck only.");
  }

  void OutputParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    prm.declare_entry("Directory", "output/dem", Anything(),
                      "Output directory (written as DIRECTORY.partial and "
                      "renamed when the run completes).");
    prm.declare_entry("Sample interval", "100", Integer(1),
                      "Steps between rows of timeseries.csv, >= 1.");
    prm.declare_entry("Snapshot interval", "0", Integer(0),
                      "Steps between HDF5 snapshots (with snapshots.xdmf for "
                      "ParaView); 0: the first and the last state only.");
    prm.declare_entry("Checkpoint interval", "0", Integer(0),
                      "Steps between checkpoints; 0: none.");
    prm.declare_entry("Checkpoint file", "", Anything(),
                      "Checkpoint path; empty: DIRECTORY.checkpoint.");
    prm.declare_entry("Restart file", "", Anything(),
                      "Continue from this checkpoint (the same physics "
                      "parameters are required); empty: a fresh start.");
    prm.declare_entry("Progress interval", "10", Double(),
                      "Wall seconds between progress lines (s), > 0.");
    prm.declare_entry("LAMMPS export", "false", Bool(),
                      "Also write lammps/system.data and lammps/in.lammps: "
                      "the initial state and contact law for LAMMPS.");
    prm.leave_subsection();
  }

  void OutputParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    directory = prm.get("Directory");
    sample_interval = prm.get_integer("Sample interval");
    snapshot_interval = prm.get_integer("Snapshot interval");
    checkpoint_interval = prm.get_integer("Checkpoint interval");
    checkpoint_file = prm.get("Checkpoint file");
    restart_file = prm.get("Restart file");
    progress_interval = prm.get_double("Progress interval");
    lammps_export = prm.get_bool("LAMMPS export");
    prm.leave_subsection();
  }

  void OutputParameters::check() const
  {
    require(progress_interval > 0., "Output", "Progress interval",
            progress_interval, "be > 0 (s)");
  }

  void SplitCylinderParameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Split cylinder");
    prm.declare_entry("Length", "0.01", Double(),
                      "Axial length L of the periodic cylinder (m), > 0. The "
                      "radius follows from the number of spheres and the "
                      "volume fraction reached at the pressure.");
    prm.declare_entry("Interface angle", "30", Double(),
                      "alpha (degrees), in [0, 90): the material interface "
                      "as in the continuum geometry; material 0 (Friction's "
                      "first entry) is the side holding the cut point A = "
                      "(-R, 0).");
    prm.declare_entry("Interface offset", "0", Double(),
                      "Offset c of the interface as a fraction of the "
                      "radius, |c| < 1.");
    prm.declare_entry("Wall speed", "0", Double(),
                      "Relative axial speed V of the wall halves (m/s), >= "
                      "0: +V/2 for y > 0, -V/2 for y < 0; 0 chooses V = 10 I "
                      "sqrt(p / rho) from the target inertial number.");
    prm.declare_entry("Target inertial number", "0.01", Double(),
                      "Inertial number aimed at in the zone (dimensionless), "
                      "in (0, 1]; the one reached is measured and reported.");
    prm.declare_entry("Transient displacement", "10", Double(),
                      "Wall displacement V t before averaging, in mean grain "
                      "diameters, >= 0.");
    prm.declare_entry("Averaging displacement", "20", Double(),
                      "Wall displacement averaged over, in mean grain "
                      "diameters, > 0.");
    prm.declare_entry("Sample interval", "200", Integer(1),
                      "Steps between coarse-graining samples, >= 1.");
    prm.declare_entry("Kernel width", "1", Double(),
                      "Width w of the coarse-graining kernel, in mean grain "
                      "diameters, > 0.");
    prm.declare_entry("Grid spacing", "0.5", Double(),
                      "Spacing of the field grid, in mean grain diameters, "
                      "> 0.");
    prm.declare_entry("Blocks", "4", Integer(2),
                      "Independent time blocks of the averaging window (the "
                      "error bars), >= 2.");
    prm.declare_entry("Compressed state", "", Anything(),
                      "File of the state at the end of the compression: "
                      "read and the compression skipped if it exists "
                      "(refused unless the particles, contact law, length, "
                      "pressure and run settings match), else written "
                      "there when the compression ends. Runs that differ "
                      "only in the interface, the wall speed, the "
                      "displacements and the coarse-graining share it. "
                      "Empty: neither.");
    prm.declare_entry("Wall roughness", "random", Selection("random|lattice"),
                      "random: wall spheres with radii drawn from the "
                      "spheres' distribution, centres jittered radially by "
                      "+-r_min/2; lattice: equal wall spheres of radius "
                      "r_max on the same staggered rings, no jitter (a "
                      "smoother wall).");
    prm.declare_entry("Preparation", "first material",
                      Selection("first material|own materials"),
                      "first material: every sphere is compressed with "
                      "material 0's friction and the materials are set by "
                      "the side of the interface when the shear starts (so "
                      "the shear starts from the nominal interface); own "
                      "materials: the materials are set by the side of the "
                      "interface at the random placement, each compressed "
                      "with its own friction, and kept.");
    prm.leave_subsection();
  }

  void SplitCylinderParameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Split cylinder");
    length = prm.get_double("Length");
    interface_angle = prm.get_double("Interface angle");
    interface_offset = prm.get_double("Interface offset");
    wall_speed = prm.get_double("Wall speed");
    target_inertial_number = prm.get_double("Target inertial number");
    transient_displacement = prm.get_double("Transient displacement");
    averaging_displacement = prm.get_double("Averaging displacement");
    sample_interval = prm.get_integer("Sample interval");
    kernel_width = prm.get_double("Kernel width");
    grid_spacing = prm.get_double("Grid spacing");
    blocks = prm.get_integer("Blocks");
    compressed_state = prm.get("Compressed state");
    wall_roughness = prm.get("Wall roughness");
    preparation = prm.get("Preparation");
    prm.leave_subsection();
  }

  void SplitCylinderParameters::check() const
  {
    const char *s = "Split cylinder";
    require(length > 0., s, "Length", length, "be > 0 (m)");
    require(interface_angle >= 0. && interface_angle < 90., s,
            "Interface angle", interface_angle, "lie in [0, 90) (degrees)");
    require(std::fabs(interface_offset) < 1., s, "Interface offset",
            interface_offset, "lie in (-1, 1) (fraction of the radius)");
    require(wall_speed >= 0., s, "Wall speed", wall_speed, "be >= 0 (m/s)");
    require(target_inertial_number > 0. && target_inertial_number <= 1., s,
            "Target inertial number", target_inertial_number, "lie in (0, 1]");
    require(transient_displacement >= 0., s, "Transient displacement",
            transient_displacement, "be >= 0 (grain diameters)");
    require(averaging_displacement > 0., s, "Averaging displacement",
            averaging_displacement, "be > 0 (grain diameters)");
    require(kernel_width > 0., s, "Kernel width", kernel_width,
            "be > 0 (grain diameters)");
    require(grid_spacing > 0. && grid_spacing <= kernel_width, s,
            "Grid spacing", grid_spacing,
            "be > 0 and at most the kernel width (grain diameters)");
  }

  void DemParameters::declare(ParameterHandler &prm)
  {
    SplitCylinderParameters::declare(prm);
    ParticleParameters::declare(prm);
    ContactSection::declare(prm);
    BoxParameters::declare(prm);
    PressureParameters::declare(prm);
    RunControl::declare(prm);
    OutputParameters::declare(prm);
  }

  void DemParameters::parse(ParameterHandler &prm)
  {
    particles.parse(prm);
    contact.parse(prm);
    box.parse(prm);
    pressure.parse(prm);
    run.parse(prm);
    output.parse(prm);
    cylinder.parse(prm);
    check();
  }

  void DemParameters::check() const
  {
    particles.check();
    const bool cyl = box.walls == "split cylinder";
    contact.check(particles.materials == "halves" || cyl ? 2 : 1);
    if (cyl)
      {
        cylinder.check();
        require(pressure.pressure > 0., "Pressure control", "Pressure",
                pressure.pressure,
                "be > 0 (Pa) for a split cylinder (the wall's radial servo "
                "holds it)");
        require(box.shear_rate == 0., "Box", "Shear rate", box.shear_rate,
                "be 0 for a split cylinder (its walls move with 'Wall "
                "speed')");
      }
    if (run.engine == "lammps")
      {
        if (!cyl)
          throw InputError(
            "'Engine = lammps' in subsection 'Run' covers the split cylinder "
            "only (Box/Walls = split cylinder), not '" + box.walls +
            "': a box compressed from a gas on its servo needs the servo's "
            "affine scaling and the Lees-Edwards shear's velocity remap at "
            "once, which one LAMMPS fix deform cannot give. Fix: 'Engine = "
            "native'; a plane-shear point takes its shear (after the native "
            "compression) to LAMMPS through `shearzone calibrate` with "
            "'Plane shear/Engine = lammps'; 'Output/LAMMPS export = true' "
            "exports a periodic box.");
        if (!output.restart_file.empty() || !cylinder.compressed_state.empty())
          throw InputError("'Output/Restart file' and 'Split cylinder/"
                           "Compressed state' are native checkpoints; a LAMMPS "
                           "run starts from the placement. Fix: leave both "
                           "empty with 'Run/Engine = lammps'.");
      }
    box.check();
    pressure.check();
    run.check();
    output.check();
    if (contact.law.normal_law == NormalLaw::hertz &&
        contact.law.damping == DampingMode::constant_rate &&
        contact.law.normal_damping_rate > 0.)
      throw InputError(
        "'Damping = constant rate' with 'Normal law = hertz' gives a "
        "restitution that depends on the impact speed, which the time-step "
        "check and the tests do not cover. Fix: 'set Damping = restitution' "
        "in subsection 'Contact' (or Normal damping rate = 0).");
  }

  std::uint64_t DemParameters::physics_hash() const { return hash(true); }

  std::uint64_t DemParameters::compression_hash() const { return hash(false); }

  std::uint64_t DemParameters::hash(const bool with_shear) const
  {
    std::ostringstream s;
    s.precision(17);
    const auto &c = contact.law;
    s << particles.number << ' ' << particles.min_radius << ' '
      << particles.radius_ratio << ' ' << particles.density << ' '
      << particles.seed << ' ' << particles.materials << ' '
      << static_cast<int>(c.normal_law) << ' ' << c.normal_stiffness << ' '
      << c.tangential_stiffness_ratio << ' ' << static_cast<int>(c.damping)
      << ' ' << c.restitution << ' ' << c.normal_damping_rate << ' '
      << c.tangential_damping_ratio << ' ' << static_cast<int>(c.mixing);
    for (const double m : c.friction)
      s << ' ' << m;
    // the default convention leaves the hashes of earlier runs as they were
    if (c.tangential_convention != TangentialConvention::gran_hooke_history)
      s << " tangential " << static_cast<int>(c.tangential_convention);
    s << ' ' << box.initial_volume_fraction << ' ' << box.aspect[0] << ' '
      << box.aspect[1] << ' ' << box.aspect[2] << ' ' << box.shear_rate << ' '
      << box.walls << ' ' << pressure.pressure << ' ' << pressure.servo_rate
      << ' ' << pressure.servo_velocity << ' ' << run.time_step << ' '
      << run.skin << ' ' << run.overlap_limit;
    // the split cylinder's entries only where they matter, so that the
    // hashes of other scenes (and their checkpoints) are unchanged; the
    // wall and the preparation only where they are not the defaults (a
    // preparation with the materials placed first compresses each
    // interface differently)
    std::ostringstream variant;
    variant.precision(17);
    if (cylinder.wall_roughness != "random")
      variant << " wall " << cylinder.wall_roughness;
    if (cylinder.preparation != "first material")
      variant << " preparation " << cylinder.preparation << ' '
              << cylinder.interface_angle << ' ' << cylinder.interface_offset;
    if (box.walls == "split cylinder" && !with_shear)
      s << ' ' << cylinder.length << " compression" << variant.str();
    else if (box.walls == "split cylinder")
      s << ' ' << cylinder.length << ' ' << cylinder.interface_angle << ' '
        << cylinder.interface_offset << ' ' << cylinder.wall_speed << ' '
        << cylinder.target_inertial_number << ' '
        << cylinder.transient_displacement << ' '
        << cylinder.averaging_displacement << ' ' << cylinder.sample_interval
        << ' ' << cylinder.kernel_width << ' ' << cylinder.grid_spacing << ' '
        << cylinder.blocks << variant.str();
    return fnv1a(s.str());
  }

  DemParameters read_parameters(const std::string &file_or_text,
                                const bool is_text, std::string *complete,
                                const std::vector<std::string> &overrides)
  {
    ParameterHandler prm;
    DemParameters::declare(prm);
    parse_parameter_input(file_or_text, prm, is_text, "dem", overrides);
    DemParameters p;
    p.parse(prm);
    if (complete)
      {
        std::ostringstream out;
        prm.print_parameters(out, ParameterHandler::PRM);
        *complete = out.str();
      }
    return p;
  }
} // namespace shearzone::particles
