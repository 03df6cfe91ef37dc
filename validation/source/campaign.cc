#include <deal.II/base/parameter_handler.h>

#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/common/parameters.h>
#include <shearzone/rheology/calibration_table.h>
#include <shearzone/validation/campaign.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace shearzone::validation
{
  using dealii::ParameterHandler;
  namespace fs = std::filesystem;

  namespace
  {
    /// groups of runs a campaign file may declare
    constexpr unsigned int max_groups = 32;

    std::string number(const double x)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%g", x);
      return b;
    }

    /// the shortest text that reads back as @p x (as Python's repr)
    std::string exact(const double x)
    {
      char b[40];
      for (int p = 1; p <= 17; ++p)
        {
          std::snprintf(b, sizeof b, "%.*g", p, x);
          // an exponent only where a plain number would need one
          const bool plain = std::strchr(b, 'e') == nullptr ||
                             std::abs(x) < 1e-4 || std::abs(x) >= 1e16;
          if (std::strtod(b, nullptr) == x && plain)
            break;
        }
      return b;
    }

    std::string trim(const std::string &s)
    {
      const auto a = s.find_first_not_of(" \t");
      if (a == std::string::npos)
        return "";
      return s.substr(a, s.find_last_not_of(" \t") - a + 1);
    }

    std::vector<std::string> split(const std::string &text, const char sep)
    {
      std::vector<std::string> out;
      std::stringstream in(text);
      std::string item;
      while (std::getline(in, item, sep))
        if (!trim(item).empty())
          out.push_back(trim(item));
      return out;
    }

    std::vector<double> numbers(const std::string &text,
                                const std::string &section,
                                const std::string &entry)
    {
      return parse_number_list(text, section, entry);
    }

    /**
     * Continuum/Nonlocal amplitude into @p c: "calibrated" (the table's),
     * "A" (every material) or items "mu = X: A" and at most one "A" (the
     * others'), each A in (0, 100].
     */
    void parse_amplitudes(const std::string &text, Campaign &c)
    {
      const std::string s = "Continuum", e = "Nonlocal amplitude";
      c.nonlocal_amplitudes.clear();
      c.nonlocal_default_amplitude.reset();
      c.nonlocal_amplitude_from_table = trim(text) == "calibrated";
      if (c.nonlocal_amplitude_from_table)
        return;
      for (const std::string &item : split(text, ','))
        {
          const auto colon = item.find(':');
          const auto value = numbers(
            colon == std::string::npos ? item : item.substr(colon + 1), s, e);
          if (value.size() != 1)
            throw InputError("Parameter '" + e + "' in subsection '" + s +
                             "': '" + item + "' is not 'mu = X: A' or 'A'. "
                             "Fix: e.g. 'mu = 0: 0.45, mu = 0.5: 0.45'.");
          require_parameter(value[0] > 0. && value[0] <= 100., s, e, value[0],
                            "lie in (0, 100]");
          bool twice = false;
          if (colon == std::string::npos)
            {
              twice = c.nonlocal_default_amplitude.has_value();
              c.nonlocal_default_amplitude = value[0];
            }
          else
            {
              const double mu = rheology::parse_calibrated_name(
                trim(item.substr(0, colon)), s + "/" + e);
              for (const auto &kv : c.nonlocal_amplitudes)
                twice = twice || kv.first == mu;
              c.nonlocal_amplitudes.emplace_back(mu, value[0]);
            }
          if (twice)
            throw InputError("Parameter '" + e + "' in subsection '" + s +
                             "' gives '" + trim(item) + "' twice. Fix: one "
                             "amplitude per material.");
        }
      if (c.nonlocal_amplitudes.empty() && !c.nonlocal_default_amplitude)
        throw InputError("Parameter '" + e + "' in subsection '" + s +
                         "' is empty. Fix: e.g. 0.48.");
    }

    /// "", "_mixmean", "_mixgeometric" or "_mixmax"
    std::string mixing_suffix(const std::string &mixing)
    {
      if (mixing == "arithmetic mean")
        return "_mixmean";
      if (mixing == "geometric mean")
        return "_mixgeometric";
      if (mixing == "maximum")
        return "_mixmax";
      return "";
    }

    /// "[_wallL][_prepOwn]": the wall where it is not random, the
    /// preparation where it is not the first material
    std::string variant_suffix(const std::string &wall,
                               const std::string &preparation)
    {
      std::string n;
      if (wall == "lattice")
        n += "_wallL";
      if (preparation == "own materials")
        n += "_prepOwn";
      return n;
    }

    std::string group_section(const unsigned int k)
    {
      return "Runs " + std::to_string(k);
    }

    void declare(ParameterHandler &prm)
    {
      using namespace dealii::Patterns;
      prm.enter_subsection("Campaign");
      prm.declare_entry("Name", "validation", Anything(),
                        "Name of the campaign, recorded in its directory: a "
                        "directory that holds another campaign is refused.");
      prm.declare_entry("Directory", "output/validation", Anything(),
                        "The campaign's directory: runs/ (every DEM run and "
                        "continuum solve, kept: a finished run is never "
                        "repeated) and report/. Relative to the working "
                        "directory.");
      prm.declare_entry("Jobs", "1", Integer(1, 64),
                        "Runs at the same time (each DEM run on 'DEM/Threads' "
                        "threads).");
      prm.declare_entry("Systems", "A: 0, 0.5; C: 0.1, 0.5", Anything(),
                        "The systems, ';'-separated, each 'NAME: mu1, mu2' "
                        "with the microscopic frictions of material 1 (the "
                        "side of the cut point A) and material 2, each in "
                        "[0, 10].");
      prm.leave_subsection();

      prm.enter_subsection("Calibration");
      prm.declare_entry("Table", "results/calibration/mu_eff.csv", Anything(),
                        "The calibrated laws (mu_eff.csv of `shearzone "
                        "calibrate`): the predictions at each zone's "
                        "inertial number and the continuum's materials.");
      prm.declare_entry("Campaign", "", Anything(),
                        "The calibration campaign (a `shearzone calibrate` "
                        "file) that writes Table: points are added to it "
                        "where a material is missing or a zone's inertial "
                        "number lies outside its measured points. Empty: "
                        "such a campaign is refused (or its predictions "
                        "marked as extrapolated).");
      prm.leave_subsection();

      prm.enter_subsection("DEM");
      prm.declare_entry("Minimum radius", "5e-4", Double(0.),
                        "r_min (m), > 0; radii uniform in [r_min, ratio "
                        "r_min]. R and L of the runs are in r_min.");
      prm.declare_entry("Radius ratio", "1.3", Double(1., 3.),
                        "r_max / r_min.");
      prm.declare_entry("Density", "2500", Double(0.), "Grain density (kg/m^3).");
      prm.declare_entry("Pressure", "100", Double(0.),
                        "Confining pressure p of the wall's radial servo (Pa).");
      prm.declare_entry("Stiffness", "1e4", Double(0.),
                        "kappa = k_n / (p d) of the linear spring, as the "
                        "calibration's plane shear.");
      prm.declare_entry("Restitution coefficient", "0.5", Double(0., 1.),
                        "Normal restitution of a binary collision.");
      prm.declare_entry("Seed", "1", Integer(0), "Seed of the placement.");
      prm.declare_entry("Sample interval", "200", Integer(1),
                        "Steps between samples of the coarse-grained fields.");
      prm.declare_entry("Kernel width", "1", Double(0.),
                        "Coarse-graining kernel width (in d).");
      prm.declare_entry("Grid spacing", "0.5", Double(0.),
                        "Coarse-graining grid spacing (in d).");
      prm.declare_entry("Checkpoint interval", "20000", Integer(1),
                        "Steps between checkpoints of a run (an interrupted "
                        "run continues from its last one, bitwise).");
      prm.declare_entry("Threads", "1", Integer(1, 64),
                        "OpenMP threads of each DEM run.");
      prm.leave_subsection();

      for (unsigned int k = 1; k <= max_groups; ++k)
        {
          prm.enter_subsection(group_section(k));
          prm.declare_entry("Systems", k == 1 ? "A, C" : "", Anything(),
                            "Systems of this group of runs (names of "
                            "Campaign/Systems, comma-separated; empty: no "
                            "group). The group is every combination of its "
                            "systems, angles, offsets and inertial numbers.");
          prm.declare_entry("Interface angles", "0, 15, 30, 45, 60",
                            Anything(),
                            "Interface angles alpha (degrees), each in [0, 90).");
          prm.declare_entry("Interface offsets", "0", Anything(),
                            "Interface offsets c / R, each with |c| < 0.9 R.");
          prm.declare_entry("Radius", "40", Double(0.),
                            "Cylinder radius R in r_min, in [5, 200].");
          prm.declare_entry("Length", "20", Double(0.),
                            "Axial length L in r_min, in [4, 200].");
          prm.declare_entry("Inertial numbers", "0.03", Anything(),
                            "Target inertial numbers I, each in (0, 0.3]: the "
                            "wall speed is V = 10 I sqrt(p / rho).");
          prm.declare_entry("Transient displacement", "10", Double(0.),
                            "Wall displacement before averaging (in d).");
          prm.declare_entry("Averaging displacement", "40", Double(0.),
                            "Wall displacement averaged over (in d), > 0.");
          prm.declare_entry("Blocks", "4", Integer(2, 64),
                            "Blocks of the averaging window (error bars: "
                            "standard errors of the block means).");
          prm.declare_entry("Engine", "native", Selection("native|lammps"),
                            "DEM engine of the group's runs: native (the "
                            "project's) or lammps (Run/Engine = lammps of "
                            "`shearzone dem`: the deck run by LAMMPS on "
                            "'DEM/Threads' MPI processes and analysed as a "
                            "native run; no shared compression, and an "
                            "interrupted run starts again).");
          prm.declare_entry("Friction mixing", "minimum",
                            Selection("minimum|arithmetic mean|geometric "
                                      "mean|maximum"),
                            "Friction of the contacts between the two "
                            "materials (the DEM's Contact/Friction mixing): "
                            "min(mu1, mu2), their arithmetic or geometric "
                            "mean, or max(mu1, mu2).");
          prm.declare_entry("Wall roughness", "random",
                            Selection("random|lattice"),
                            "The DEM's wall (its Split cylinder/Wall "
                            "roughness): random (radii from the spheres' "
                            "distribution, jittered radially) or lattice "
                            "(equal spheres of r_max, no jitter).");
          prm.declare_entry("Preparation", "first material",
                            Selection("first material|own materials"),
                            "The DEM's preparation (its Split cylinder/"
                            "Preparation): first material (compressed with "
                            "material 1's friction, the materials set by the "
                            "side of the interface when the shear starts) or "
                            "own materials (set at the placement, each "
                            "compressed with its own friction).");
          prm.leave_subsection();
        }

      prm.enter_subsection("Continuum");
      prm.declare_entry("Models", "quasi-static, mu(I)",
                        MultipleSelection("quasi-static|mu(I)|nonlocal"),
                        "Continuum models compared with each DEM run: "
                        "quasi-static (the calibrated mu_eff of each "
                        "material at the zone's inertial number), mu(I) "
                        "(the calibrated laws at the run's wall speed, "
                        "pressure, grain size and density), nonlocal (the "
                        "nonlocal granular fluidity model with those laws "
                        "and Nonlocal amplitude).");
      prm.declare_entry("Nonlocal amplitude", "calibrated", Anything(),
                        "The amplitude A of the nonlocal model's solves: "
                        "'calibrated', each material's A from the "
                        "calibration table (its nonlocal_A column, which "
                        "`shearzone calibrate` pools from the fits named by "
                        "its Campaign/Nonlocal amplitudes); or, each in (0, "
                        "100], one number for every material (0.48: Henann "
                        "and Kamrin's glass beads), or per microscopic "
                        "friction, 'mu = 0: 0.454, mu = 0.5: 0.45' (every "
                        "material of the runs named; a number alone among "
                        "them is the default of the others).");
      prm.declare_entry("Sample grid points", "81", Integer(11, 1001),
                        "Points per axis of the grid on which each solve's "
                        "solution is sampled (grid.csv).");
      prm.declare_entry("Stations", "0.25, 0.5, 0.75", Anything(),
                        "Stations of the velocity profiles and zone widths: "
                        "fractions, each in (0, 1), of each centre-line "
                        "segment's length from the interface.");
      prm.leave_subsection();

      prm.enter_subsection("Tolerances");
      prm.declare_entry("Sigmas", "3", Double(0.),
                        "A difference passes within this many combined "
                        "standard errors.");
      prm.declare_entry("Percent", "10", Double(0.),
                        "Where the DEM value has no error bar, a difference "
                        "passes within this many percent.");
      prm.declare_entry("Velocity RMS", "0.1", Double(0.),
                        "The velocity profiles' RMS difference from the "
                        "DEM's passes below this (in units of V).");
      prm.leave_subsection();
    }

    std::vector<System> read_systems(const std::string &text)
    {
      std::vector<System> out;
      const std::string where =
        "Parameter 'Systems' in subsection 'Campaign'";
      for (const std::string &item : split(text, ';'))
        {
          const auto colon = item.find(':');
          if (colon == std::string::npos)
            throw InputError(where + ": '" + item + "' is not 'NAME: mu1, "
                             "mu2'. Fix: e.g. 'A: 0, 0.5; C: 0.1, 0.5'.");
          System s;
          s.name = trim(item.substr(0, colon));
          const auto mu = numbers(item.substr(colon + 1), "Campaign", "Systems");
          if (s.name.empty() || mu.size() != 2 ||
              s.name.find_first_of(" /,;:\t") != std::string::npos)
            throw InputError(where + ": '" + item + "' needs a name without "
                             "spaces or separators and two frictions. Fix: "
                             "e.g. 'A: 0, 0.5'.");
          s.mu1 = mu[0];
          s.mu2 = mu[1];
          for (const double m : mu)
            require_parameter(m >= 0. && m <= 10., "Campaign", "Systems", m,
                              "lie in [0, 10]");
          for (const auto &o : out)
            if (o.name == s.name)
              throw InputError(where + ": the system '" + s.name +
                               "' is declared twice.");
          out.push_back(s);
        }
      if (out.empty())
        throw InputError(where + " is empty. Fix: e.g. 'A: 0, 0.5'.");
      return out;
    }
  } // namespace

  double DemSettings::inertial_time() const
  {
    return diameter() * std::sqrt(density / pressure);
  }

  std::string RunSpec::name() const
  {
    std::string n = system.name + "_alpha" + number(alpha_deg);
    if (offset_over_R != 0.)
      n += "_c" + number(offset_over_R);
    n += "_R" + number(radius) + "_L" + number(length) + "_I" +
         number(inertial_number);
    if (transient != 10. || averaging != 40. || blocks != 4)
      n += "_T" + number(transient) + "_W" + number(averaging) + "_B" +
           std::to_string(blocks);
    if (engine != "native")
      n += "_" + engine;
    return n + mixing_suffix(mixing) + variant_suffix(wall_roughness, preparation);
  }

  std::string RunSpec::compression_name() const
  {
    std::string n = system.name;
    if (preparation != "first material")
      {
        n += "_alpha" + number(alpha_deg);
        if (offset_over_R != 0.)
          n += "_c" + number(offset_over_R);
      }
    return n + "_R" + number(radius) + "_L" + number(length) +
           mixing_suffix(mixing) + variant_suffix(wall_roughness, preparation);
  }

  unsigned int RunSpec::spheres(const DemSettings &dem) const
  {
    // mean sphere volume of radii uniform in [1, ratio] r_min, in r_min^3
    const double q = dem.radius_ratio;
    const double mean_volume =
      4. / 3. * M_PI * (q * q * q * q - 1.) / (4. * (q - 1.));
    return static_cast<unsigned int>(
      std::lround(0.6 * M_PI * radius * radius * length / mean_volume));
  }

  double RunSpec::wall_speed(const DemSettings &dem) const
  {
    return 10. * inertial_number * std::sqrt(dem.pressure / dem.density);
  }

  std::string Campaign::run_directory(const RunSpec &r) const
  {
    return directory + "/runs/" + r.name();
  }

  std::string Campaign::dem_parameter_file(const RunSpec &r,
                                           const bool restart) const
  {
    const double d = dem.diameter(), ti = dem.inertial_time();
    const double v = r.wall_speed(dem);
    // compression (at most 2000 t_i) plus the wall displacement
    const double end = 2000. * ti + (r.transient + r.averaging) * d / v;
    std::ostringstream o;
    o << "# Split cylinder " << r.name() << ": system " << r.system.name
      << " (mu1 = " << exact(r.system.mu1) << ", mu2 = " << r.system.mu2
      << "), written by `shearzone validate` for the campaign '" << name
      << "'\n"
      << "subsection Particles\n"
      << "  set Number = " << r.spheres(dem) << "\n"
      << "  set Minimum radius = " << exact(dem.min_radius) << "\n"
      << "  set Radius ratio = " << exact(dem.radius_ratio) << "\n"
      << "  set Density = " << exact(dem.density) << "\n"
      << "  set Seed = " << dem.seed << "\n"
      << "end\n"
      << "subsection Contact\n"
      << "  set Normal law = linear\n"
      << "  set Normal stiffness = " << exact(dem.stiffness * dem.pressure * d) << "\n"
      << "  set Damping = restitution\n"
      << "  set Restitution coefficient = " << exact(dem.restitution) << "\n"
      << "  set Friction = " << exact(r.system.mu1) << ", " << exact(r.system.mu2) << "\n"
      << "  set Friction mixing = " << r.mixing << "\n"
      << "end\n"
      << "subsection Box\n"
      << "  set Walls = split cylinder\n"
      << "end\n"
      << "subsection Pressure control\n"
      << "  set Pressure = " << exact(dem.pressure) << "\n"
      << "  set Servo rate = " << exact(0.1 / ti) << "\n"
      << "end\n"
      << "subsection Split cylinder\n"
      << "  set Length = " << exact(r.length * dem.min_radius) << "\n"
      << "  set Interface angle = " << exact(r.alpha_deg) << "\n"
      << "  set Interface offset = " << exact(r.offset_over_R) << "\n"
      << "  set Target inertial number = " << exact(r.inertial_number) << "\n"
      << "  set Transient displacement = " << exact(r.transient) << "\n"
      << "  set Averaging displacement = " << exact(r.averaging) << "\n"
      << "  set Sample interval = " << dem.sample_interval << "\n"
      << "  set Kernel width = " << exact(dem.kernel_width) << "\n"
      << "  set Grid spacing = " << exact(dem.grid_spacing) << "\n"
      << "  set Blocks = " << r.blocks << "\n";
    // the shared compression is a native state; a LAMMPS run compresses
    // its own packing
    const bool lammps = r.engine == "lammps";
    if (!lammps)
      o << "  set Compressed state = " << directory << "/runs/"
        << r.compression_name() << ".compressed\n";
    // the variants only where they are not the defaults, so that the
    // parameter files of the runs before them are unchanged
    if (r.wall_roughness != "random")
      o << "  set Wall roughness = " << r.wall_roughness << "\n";
    if (r.preparation != "first material")
      o << "  set Preparation = " << r.preparation << "\n";
    o
      << "end\n"
      << "subsection Run\n"
      << "  set End time = " << exact(end) << "\n"
      << "  set Threads = " << dem.threads << "\n";
    if (lammps)
      o << "  set Engine = lammps\n"
        << "  set Processes = " << dem.threads << "\n";
    o << "end\n"
      << "subsection Output\n"
      << "  set Directory = " << run_directory(r) << "\n"
      << "  set Checkpoint interval = " << dem.checkpoint_interval << "\n"
      << "  set Progress interval = 60\n";
    if (restart && !lammps)
      o << "  set Restart file = " << run_directory(r) << ".checkpoint\n";
    o << "end\n";
    return o.str();
  }

  Campaign read_campaign(const ParameterFileInput &input)
  {
    ParameterHandler prm;
    declare(prm);
    parse_parameter_input(input.file, prm, false, "validate", input.overrides);
    Campaign c;
    c.file = input.file;
    prm.enter_subsection("Campaign");
    c.name = trim(prm.get("Name"));
    c.directory = output_directory_name(prm.get("Directory"),
                                        "Campaign/Directory");
    c.jobs = prm.get_integer("Jobs");
    c.systems = read_systems(prm.get("Systems"));
    prm.leave_subsection();
    if (c.name.empty())
      throw InputError("Parameter 'Name' in subsection 'Campaign' is empty. "
                       "Fix: name the campaign.");

    prm.enter_subsection("Calibration");
    c.table = prm.get("Table");
    c.calibration_campaign = prm.get("Campaign");
    prm.leave_subsection();

    prm.enter_subsection("DEM");
    c.dem.min_radius = prm.get_double("Minimum radius");
    c.dem.radius_ratio = prm.get_double("Radius ratio");
    c.dem.density = prm.get_double("Density");
    c.dem.pressure = prm.get_double("Pressure");
    c.dem.stiffness = prm.get_double("Stiffness");
    c.dem.restitution = prm.get_double("Restitution coefficient");
    c.dem.seed = prm.get_integer("Seed");
    c.dem.sample_interval = prm.get_integer("Sample interval");
    c.dem.kernel_width = prm.get_double("Kernel width");
    c.dem.grid_spacing = prm.get_double("Grid spacing");
    c.dem.checkpoint_interval = prm.get_integer("Checkpoint interval");
    c.dem.threads = prm.get_integer("Threads");
    prm.leave_subsection();
    require_parameter(c.dem.min_radius > 0., "DEM", "Minimum radius",
                      c.dem.min_radius, "be > 0 (m)");
    require_parameter(c.dem.density > 0., "DEM", "Density", c.dem.density,
                      "be > 0 (kg/m^3)");
    require_parameter(c.dem.pressure > 0., "DEM", "Pressure", c.dem.pressure,
                      "be > 0 (Pa)");
    require_parameter(c.dem.stiffness >= 100., "DEM", "Stiffness",
                      c.dem.stiffness, "be >= 100");
    require_parameter(c.dem.restitution > 0., "DEM", "Restitution coefficient",
                      c.dem.restitution, "lie in (0, 1]");
    require_parameter(c.dem.kernel_width > 0., "DEM", "Kernel width",
                      c.dem.kernel_width, "be > 0 (in d)");
    require_parameter(c.dem.grid_spacing > 0., "DEM", "Grid spacing",
                      c.dem.grid_spacing, "be > 0 (in d)");

    std::set<std::string> names;
    for (unsigned int k = 1; k <= max_groups; ++k)
      {
        const std::string section = group_section(k);
        prm.enter_subsection(section);
        const auto systems = split(prm.get("Systems"), ',');
        const auto angles =
          numbers(prm.get("Interface angles"), section, "Interface angles");
        const auto offsets =
          numbers(prm.get("Interface offsets"), section, "Interface offsets");
        const auto inertial =
          numbers(prm.get("Inertial numbers"), section, "Inertial numbers");
        RunSpec base;
        base.radius = prm.get_double("Radius");
        base.length = prm.get_double("Length");
        base.transient = prm.get_double("Transient displacement");
        base.averaging = prm.get_double("Averaging displacement");
        base.blocks = prm.get_integer("Blocks");
        base.engine = prm.get("Engine");
        base.mixing = prm.get("Friction mixing");
        base.wall_roughness = prm.get("Wall roughness");
        base.preparation = prm.get("Preparation");
        base.group = k;
        prm.leave_subsection();
        if (systems.empty())
          continue;
        require_parameter(base.radius >= 5. && base.radius <= 200., section,
                          "Radius", base.radius, "lie in [5, 200] (r_min)");
        require_parameter(base.length >= 4. && base.length <= 200., section,
                          "Length", base.length, "lie in [4, 200] (r_min)");
        require_parameter(base.averaging > 0., section,
                          "Averaging displacement", base.averaging,
                          "be > 0 (in d)");
        for (const double a : angles)
          require_parameter(a >= 0. && a < 90., section, "Interface angles", a,
                            "lie in [0, 90) (degrees)");
        for (const double o : offsets)
          require_parameter(std::abs(o) < 0.9, section, "Interface offsets", o,
                            "have |c / R| < 0.9");
        for (const double I : inertial)
          require_parameter(I > 0. && I <= 0.3, section, "Inertial numbers", I,
                            "lie in (0, 0.3]");
        if (angles.empty() || offsets.empty() || inertial.empty())
          throw InputError("Subsection '" + section + "' has systems but no "
                           "angles, offsets or inertial numbers. Fix: list "
                           "at least one of each.");
        for (const std::string &s : systems)
          {
            const auto it =
              std::find_if(c.systems.begin(), c.systems.end(),
                           [&](const System &x) { return x.name == s; });
            if (it == c.systems.end())
              throw InputError("Parameter 'Systems' in subsection '" + section +
                               "': the system '" + s + "' is not declared. "
                               "Fix: declare it in 'Campaign/Systems' "
                               "('NAME: mu1, mu2') or name one of those.");
            for (const double I : inertial)
              for (const double o : offsets)
                for (const double a : angles)
                  {
                    RunSpec r = base;
                    r.system = *it;
                    r.alpha_deg = a;
                    r.offset_over_R = o;
                    r.inertial_number = I;
                    if (names.insert(r.name()).second)
                      c.runs.push_back(r);
                  }
          }
      }
    if (c.runs.empty())
      throw InputError("The campaign has no runs. Fix: name systems in "
                       "'Runs 1/Systems' (and the other groups).");

    prm.enter_subsection("Continuum");
    for (const std::string &m : split(prm.get("Models"), ','))
      c.models.push_back(m);
    c.grid_points = prm.get_integer("Sample grid points");
    parse_amplitudes(prm.get("Nonlocal amplitude"), c);
    c.stations = numbers(prm.get("Stations"), "Continuum", "Stations");
    prm.leave_subsection();
    for (const double f : c.stations)
      require_parameter(f > 0. && f < 1., "Continuum", "Stations", f,
                        "lie in (0, 1)");
    if (std::find(c.models.begin(), c.models.end(), "nonlocal") != c.models.end())
      for (const auto &r : c.runs)
        for (const double mu : {r.system.mu1, r.system.mu2})
          c.nonlocal_amplitude(mu);
    if (c.stations.size() < 3)
      throw InputError("Parameter 'Stations' in subsection 'Continuum' needs "
                       "3 stations or more. Fix: e.g. '0.25, 0.5, 0.75'.");

    prm.enter_subsection("Tolerances");
    c.tolerances.sigmas = prm.get_double("Sigmas");
    c.tolerances.percent = prm.get_double("Percent");
    c.tolerances.velocity_rms = prm.get_double("Velocity RMS");
    prm.leave_subsection();

    // the calibration: every material of a run in the table, or a
    // campaign to add it
    const bool can_compute = !c.calibration_campaign.empty();
    if (can_compute && !fs::is_regular_file(c.calibration_campaign))
      throw InputError("Parameter 'Campaign' in subsection 'Calibration': "
                       "the file '" + c.calibration_campaign +
                       "' does not exist. Fix: name a `shearzone calibrate` "
                       "campaign file, or leave it empty.");
    if (!fs::is_regular_file(c.table))
      {
        if (!can_compute)
          throw InputError("Parameter 'Table' in subsection 'Calibration': "
                           "the calibration table '" + c.table +
                           "' does not exist and no 'Campaign' is named to "
                           "compute it. Fix: name an existing mu_eff.csv, or "
                           "the calibration campaign that writes it.");
      }
    else if (!can_compute)
      {
        const auto table = rheology::CalibrationTable::read(c.table);
        for (const RunSpec &r : c.runs)
          for (const double mu : {r.system.mu1, r.system.mu2})
            {
              const bool found =
                std::any_of(table.materials.begin(), table.materials.end(),
                            [&](const auto &m) {
                              return std::abs(m.mu - mu) < 1e-9;
                            });
              if (!found)
                throw InputError(
                  "Parameter 'Systems' in subsection 'Campaign': the system '" +
                  r.system.name + "' uses mu = " + number(mu) +
                  ", which the calibration table '" + c.table +
                  "' does not hold, and no 'Calibration/Campaign' is named "
                  "to compute it. Fix: name the calibration campaign, or "
                  "calibrate that friction first.");
            }
      }
    // the nonlocal model's calibrated amplitudes, before anything runs
    if (c.nonlocal_amplitude_from_table &&
        std::find(c.models.begin(), c.models.end(), "nonlocal") != c.models.end() &&
        fs::is_regular_file(c.table))
      {
        const auto table = rheology::CalibrationTable::read(c.table);
        for (const RunSpec &r : c.runs)
          for (const double mu : {r.system.mu1, r.system.mu2})
            for (const auto &m : table.materials)
              if (std::abs(m.mu - mu) < 1e-9 && !m.has_nonlocal_amplitude())
                throw InputError(
                  "Parameter 'Nonlocal amplitude' in subsection 'Continuum' "
                  "is 'calibrated', and the calibration table '" + c.table +
                  "' has no nonlocal amplitude for mu = " + number(mu) +
                  " (system '" + r.system.name + "'). Fix: give the "
                  "amplitudes ('mu = " + number(mu) + ": 0.45'), or pool "
                  "the fits into the table with `shearzone calibrate "
                  "CAMPAIGN.prm --report` and its Campaign/Nonlocal "
                  "amplitudes.");
      }

    // the directory: this campaign's, or new
    const std::string marker = c.directory + "/campaign.name";
    if (fs::is_regular_file(marker))
      {
        std::ifstream in(marker);
        std::string other;
        std::getline(in, other);
        if (trim(other) != c.name)
          throw InputError("Parameter 'Directory' in subsection 'Campaign': '" +
                           c.directory + "' holds the campaign '" +
                           trim(other) + "', not '" + c.name +
                           "'. Fix: another directory, or the same Name.");
      }
    else if (fs::is_directory(c.directory))
      // a new campaign's directory may hold runs made elsewhere (runs/),
      // adopted where their parameters match; anything else is refused
      for (const auto &e : fs::directory_iterator(c.directory))
        if (e.path().filename() != "runs")
          throw InputError("Parameter 'Directory' in subsection 'Campaign': '" +
                           c.directory + "' exists and is not a campaign's "
                           "directory (it holds '" +
                           e.path().filename().string() +
                           "'). Fix: another directory, or one that holds "
                           "only runs/.");

    std::ostringstream o;
    prm.print_parameters(o, ParameterHandler::PRM);
    c.complete = o.str();
    return c;
  }

  std::string parameter_documentation()
  {
    return parameter_listing(declare);
  }

  std::optional<double> Campaign::nonlocal_amplitude(const double mu) const
  {
    if (nonlocal_amplitude_from_table)
      return std::nullopt;
    for (const auto &[m, A] : nonlocal_amplitudes)
      if (std::abs(m - mu) < 1e-12)
        return A;
    if (nonlocal_default_amplitude)
      return *nonlocal_default_amplitude;
    std::ostringstream m;
    m << "Parameter 'Nonlocal amplitude' in subsection 'Continuum' gives no "
         "amplitude for the material mu = "
      << mu << ". Fix: add 'mu = " << mu << ": A' or a default A.";
    throw InputError(m.str());
  }
} // namespace shearzone::validation
