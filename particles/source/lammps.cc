#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/particles/engine.h>
#include <shearzone/particles/lammps.h>
#include <shearzone/particles/parameters.h>
#include <shearzone/particles/scene.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <numeric>
#include <regex>
#include <sstream>

namespace shearzone::particles
{
  namespace fs = std::filesystem;

  namespace
  {
    /// LAMMPS's MathSpecial::powint (repeated squaring), so that the fit
    /// below gives LAMMPS's bits
    double powint(const double x, const int n)
    {
      if (x == 0.)
        return 0.;
      int nn = n > 0 ? n : -n;
      double ww = x, yy = 1.;
      for (; nn != 0; nn >>= 1, ww *= ww)
        if (nn & 1)
          yy *= ww;
      return n > 0 ? yy : 1. / yy;
    }

    std::string number(const double x)
    {
      std::ostringstream o;
      o << std::setprecision(17) << x;
      return o.str();
    }

    /// the heavier wall: a grain-wall pair's m* = m_g m_w / (m_g + m_w)
    /// rounds to m_g when m_g / m_w is below 2^-53
    constexpr double wall_density_factor = 1e20;
  } // namespace

  double lammps_tsuji_alpha(const double cor)
  {
    // pair granular's coeff(): the same expression, term by term
    return 1.2728 - 4.2783 * cor + 11.087 * (cor * cor) -
           22.348 * (cor * cor * cor) + 27.467 * powint(cor, 4) -
           18.022 * powint(cor, 5) + 4.8218 * powint(cor, 6);
  }

  double lammps_tsuji_coefficient(const double alpha)
  {
    double lo = 0., hi = 1.1;
    if (!(alpha <= lammps_tsuji_alpha(lo) && alpha >= lammps_tsuji_alpha(hi)))
      throw InputError(
        "LAMMPS's tsuji damping reaches alpha in [" +
        number(lammps_tsuji_alpha(hi)) + ", " + number(lammps_tsuji_alpha(lo)) +
        "], not the native dashpot's " + number(alpha) +
        " (restitution below about 0.075 with the linear law). Fix: a "
        "larger 'Restitution coefficient' in subsection 'Contact', or "
        "'Run/Engine = native'.");
    for (int k = 0; k < 200 && hi - lo > 0.; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi)
          break;
        if (lammps_tsuji_alpha(mid) > alpha)
          lo = mid;
        else
          hi = mid;
      }
    // the closer of the two neighbours
    return std::fabs(lammps_tsuji_alpha(lo) - alpha) <=
               std::fabs(lammps_tsuji_alpha(hi) - alpha) ?
             lo :
             hi;
  }

  std::string granular_pair_coefficients(const ContactModel &model,
                                         const unsigned int n_types)
  {
    const ContactParameters &cp = model.parameters();
    const bool hertz = cp.normal_law == NormalLaw::hertz;
    std::string damping;
    double damp = 0.;
    if (cp.damping == DampingMode::restitution)
      {
        damping = "tsuji";
        damp = lammps_tsuji_coefficient(model.damping_factor);
      }
    else
      {
        // c_n = m* gamma_n: mass_velocity; Hertz m* gamma_n sqrt(R* delta):
        // viscoelastic (a m* with a = sqrt(R* delta))
        damping = hertz ? "viscoelastic" : "mass_velocity";
        damp = model.gamma_n;
      }
    std::ostringstream s;
    s << std::setprecision(17);
    for (unsigned int a = 0; a < n_types; ++a)
      for (unsigned int b = a; b < n_types; ++b)
        s << "pair_coeff " << a + 1 << ' ' << b + 1 << ' '
          << (hertz ? "hertz " : "hooke ") << model.kn << ' ' << damp
          << " damping " << damping << " tangential "
          << (hertz ? "mindlin " : "linear_history ")
          << model.kt_ratio * model.kn << ' ' << model.ct_ratio << ' '
          << model.friction(a, b) << '\n';
    return s.str();
  }

  ProcessOptions lammps_process_options(const std::string &dir)
  {
    ProcessOptions options = mpi_launcher_options();
    options.set.push_back("OMP_NUM_THREADS=1");
    options.working_directory = dir;
    return options;
  }

  std::vector<std::string> lammps_command_line(const std::string &command,
                                               const unsigned int processes,
                                               const std::string &input,
                                               const std::string &log)
  {
    std::vector<std::string> argv;
    if (processes > 1)
      argv = {"mpirun", "-np", std::to_string(processes)};
    std::istringstream words(command);
    std::string w;
    while (words >> w)
      argv.push_back(w);
    argv.insert(argv.end(), {"-in", input, "-log", log});
    return argv;
  }

  const std::vector<double> &DumpFrame::column(const std::string &name) const
  {
    const auto it = columns.find(name);
    if (it == columns.end())
      throw NumericalFailure("The LAMMPS dump (step " + std::to_string(step) +
                             ") has no column '" + name + "'.");
    return it->second;
  }

  std::size_t DumpFrame::size() const
  {
    return columns.empty() ? 0 : columns.begin()->second.size();
  }

  DumpReader::DumpReader(const std::string &file) : name(file), in(file)
  {
    if (!in)
      throw NumericalFailure("The LAMMPS dump '" + file +
                             "' cannot be read (did LAMMPS run to its end?).");
  }

  bool DumpReader::next(DumpFrame &frame)
  {
    std::string line;
    frame = DumpFrame();
    frame.time = std::numeric_limits<double>::quiet_NaN();
    std::size_t n = 0;
    bool any = false;
    const auto fail = [&](const std::string &what) {
      throw NumericalFailure("The LAMMPS dump '" + name + "' at step " +
                             std::to_string(frame.step) + ": " + what + ".");
    };
    while (std::getline(in, line))
      {
        if (line.rfind("ITEM: TIMESTEP", 0) == 0)
          {
            any = true;
            if (!(in >> frame.step))
              fail("no step number");
          }
        else if (line.rfind("ITEM: TIME", 0) == 0)
          {
            if (!(in >> frame.time))
              fail("no time");
          }
        else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0)
          {
            if (!(in >> n))
              fail("no atom count");
          }
        else if (line.rfind("ITEM: ATOMS", 0) == 0)
          {
            std::istringstream h(line.substr(11));
            std::vector<std::string> names;
            std::string c;
            while (h >> c)
              names.push_back(c);
            std::vector<std::vector<double> *> cols;
            for (const auto &c2 : names)
              {
                auto &v = frame.columns[c2];
                v.resize(n);
                cols.push_back(&v);
              }
            for (std::size_t i = 0; i < n; ++i)
              {
                if (!std::getline(in, line))
                  fail("the file ends after " + std::to_string(i) + " of " +
                       std::to_string(n) + " atoms");
                std::istringstream r(line);
                for (auto *col : cols)
                  {
                    std::string word;
                    if (!(r >> word))
                      fail("a short row");
                    const double x = std::strtod(word.c_str(), nullptr);
                    if (!std::isfinite(x))
                      fail("the value '" + word + "' is not a finite number");
                    (*col)[i] = x;
                  }
              }
            return true;
          }
      }
    if (any)
      fail("the file ends inside the frame");
    return false;
  }

  void check_lammps_log(const std::string &log, const std::string &finished)
  {
    std::ifstream in(log);
    if (!in)
      throw NumericalFailure("The LAMMPS log '" + log +
                             "' is missing: LAMMPS did not start.");
    std::string line;
    bool done = false;
    // printf's spelling of non-finite numbers (the input echo's INF is
    // upper case)
    const std::regex bad_number("(^|\\s)[-+]?(nan|inf)(\\s|$)");
    while (std::getline(in, line))
      {
        if (line.rfind("ERROR", 0) == 0 || line.find("Lost atoms") != std::string::npos)
          throw NumericalFailure("LAMMPS failed (" + log + "): " + line);
        if (std::regex_search(line, bad_number))
          throw NumericalFailure("LAMMPS's thermo output holds a non-finite "
                                 "value (" + log + "): " + line);
        if (line.rfind(finished, 0) == 0)
          done = true;
      }
    if (!done)
      throw NumericalFailure("LAMMPS stopped before the end of its input ('" +
                             finished + "' not in " + log + ").");
  }

  LammpsRun run_lammps(const std::string &command, const unsigned int processes,
                       const std::string &dir, const std::string &input,
                       const std::string &log, const std::string &screen)
  {
    LammpsRun run;
    run.argv = lammps_command_line(command, processes, input, log);
    for (const auto &a : run.argv)
      run.line += (run.line.empty() ? "" : " ") + a;
    run.result = run_process(run.argv, screen, lammps_process_options(dir));
    return run;
  }

  void explain_lammps_failure(const LammpsRun &run, const std::string &dir,
                              const std::string &log, const std::string &screen,
                              const std::string &what, const std::string &fix)
  {
    const std::string status = std::to_string(run.result.exit_code);
    if (!std::filesystem::exists(dir + "/" + log))
      throw NumericalFailure(what + " did not start: '" + run.line +
                             "' exited with status " + status + " (see " +
                             screen + "). Fix: " + fix);
    // the reason from the log
    check_lammps_log(dir + "/" + log, "shearzone: finished");
    throw NumericalFailure(what + " ('" + run.line + "') exited with status " +
                           status + "; see " + screen + " and " + dir + "/" + log +
                           ".");
  }

  std::map<std::string, double> lammps_marker(const std::string &log,
                                              const std::string &key)
  {
    std::ifstream in(log);
    std::string line;
    std::map<std::string, double> values;
    const std::string head = "shearzone: " + key;
    while (std::getline(in, line))
      if (line.rfind(head, 0) == 0 &&
          (line.size() == head.size() || line[head.size()] == ' '))
        {
          values.clear();
          std::istringstream s(line.substr(head.size()));
          std::string k, v;
          while (s >> k >> v)
            values[k] = std::strtod(v.c_str(), nullptr);
          values["present"] = 1.;
        }
    return values;
  }

  LammpsLoopTimes lammps_loop_times(const std::string &log)
  {
    std::ifstream in(log);
    std::string line;
    LammpsLoopTimes t;
    const std::regex loop(
      "Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps");
    std::smatch m;
    while (std::getline(in, line))
      if (std::regex_search(line, m, loop))
        {
          t.seconds += std::stod(m[1]);
          t.processes = static_cast<unsigned int>(std::stoul(m[2]));
          t.steps += std::stoull(m[3]);
        }
    return t;
  }

  std::string cylinder_data_file(const Engine &engine,
                                 const CylinderFrame &frame,
                                 const double length,
                                 const unsigned int n_types,
                                 const double grain_density,
                                 const bool velocities)
  {
    const Particles &p = engine.particles();
    // the ids by number: free spheres first (LAMMPS ids 1..n_free), then
    // the wall, as the scene places them
    std::vector<std::size_t> by_id(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        if (p.id[i] >= p.size())
          throw InputError("The split cylinder's ids are not 0..N-1.");
        by_id[p.id[i]] = i;
      }
    const std::size_t n_free = p.n_free();
    for (std::size_t k = 0; k < p.size(); ++k)
      if ((p.group[by_id[k]] == 0) != (k < n_free))
        throw InputError("The split cylinder's free spheres do not come "
                         "before its wall spheres.");
    std::ostringstream s;
    s << std::setprecision(17);
    const double half = frame.cx;
    s << "shearzone split cylinder: " << n_free << " spheres, "
      << p.size() - n_free << " wall spheres\n\n"
      << p.size() << " atoms\n"
      << n_types << " atom types\n\n"
      << -half << ' ' << half << " xlo xhi\n"
      << -half << ' ' << half << " ylo yhi\n"
      << "0 " << length << " zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t k = 0; k < p.size(); ++k)
      {
        const std::size_t i = by_id[k];
        const double r = p.radius[i];
        const double rho = p.group[i] != 0 ?
                             grain_density * wall_density_factor :
                             p.mass[i] / (4. / 3. * M_PI * r * r * r);
        s << k + 1 << ' ' << p.material[i] + 1 << ' ' << 2. * r << ' ' << rho
          << ' ' << p.x[i].x - frame.cx << ' ' << p.x[i].y - frame.cy << ' '
          << p.x[i].z << '\n';
      }
    if (velocities)
      {
        s << "\nVelocities\n\n";
        for (std::size_t k = 0; k < p.size(); ++k)
          {
            const std::size_t i = by_id[k];
            s << k + 1 << ' ' << p.v[i].x << ' ' << p.v[i].y << ' '
              << p.v[i].z << ' ' << p.w[i].x << ' ' << p.w[i].y << ' '
              << p.w[i].z << '\n';
          }
      }
    return s.str();
  }

  std::string cylinder_setup_commands(const Engine &engine,
                                      const unsigned int n_types)
  {
    const std::size_t n_free = engine.particles().n_free();
    std::ostringstream s;
    s << std::setprecision(17)
      << "units si\natom_style sphere\natom_modify map array\n"
      << "boundary f f p\ncomm_modify vel yes\n"
      << "read_data system.data\n"
      << "group free id <= " << n_free << "\n"
      << "group wall id > " << n_free << "\n"
      << "region upper block INF INF 0 INF INF INF units box\n"
      << "group upper region upper\n"
      << "group wall_up intersect wall upper\n"
      << "group wall_down subtract wall wall_up\n"
      << "\n# the contact law per type pair (type = material + 1): "
         "friction by the native mixing rule\n"
      << "pair_style granular\n"
      << granular_pair_coefficients(engine.model(), n_types)
      << "neighbor " << engine.parameters().skin << " bin\n"
      << "neigh_modify delay 0 every 1 check yes exclude group wall wall\n"
      << "timestep " << engine.parameters().time_step << "\n"
      << "fix integrate free nve/sphere\n";
    return s.str();
  }

  CylinderDeck write_cylinder_deck(const Engine &engine,
                                   const DemParameters &prm,
                                   const CylinderFrame &frame,
                                   const std::string &dir,
                                   const std::string &complete)
  {
    const Particles &p = engine.particles();
    const auto &pp = prm.particles;
    const auto &cp = prm.cylinder;
    const unsigned int n_types =
      static_cast<unsigned int>(prm.contact.law.friction.size());
    if (!prm.output.restart_file.empty() || !cp.compressed_state.empty())
      throw InputError("'Output/Restart file' and 'Split cylinder/Compressed "
                       "state' are native checkpoints; a LAMMPS run starts "
                       "from the placement. Fix: leave both empty with "
                       "'Run/Engine = lammps'.");
    CylinderDeck deck;
    deck.n_total = p.size();
    deck.n_free = p.n_free();
    const double d = pp.min_radius * (1. + pp.radius_ratio);
    const double pressure = prm.pressure.pressure, g = prm.pressure.servo_rate;
    const double V = cp.wall_speed > 0. ?
                       cp.wall_speed :
                       10. * cp.target_inertial_number *
                         std::sqrt(pressure / pp.density);
    const double dt = engine.parameters().time_step;
    deck.transient_steps = static_cast<std::uint64_t>(
      std::ceil(cp.transient_displacement * d / V / dt));
    deck.averaging_steps = static_cast<std::uint64_t>(
      std::ceil(cp.averaging_displacement * d / V / dt));
    const double ke_limit = 1e-6 * deck.n_free * pressure * d * d * d;
    const double shear_time = (cp.transient_displacement +
                               cp.averaging_displacement) * d / V;
    // the compression: the stopping rule is checked every 100 steps, up to
    // End time
    const std::uint64_t compression_steps =
      100 * (static_cast<std::uint64_t>(prm.run.end_time / dt / 100.) + 1);
    const std::uint64_t compress_print =
      std::lcm<std::uint64_t>(100, prm.output.sample_interval);
    const geometry::SplitCylinder geom(frame.radius,
                                       cp.interface_angle * M_PI / 180.,
                                       cp.interface_offset * frame.radius);
    const auto n = geom.normal();
    const double side1 = geom.material1_side();

    fs::create_directories(dir);
    // the data file: positions relative to the axis, at rest
    write_file_atomically(dir + "/system.data",
                          cylinder_data_file(engine, frame, cp.length, n_types,
                                             pp.density, false));
    write_file_atomically(dir + "/shearzone.prm", complete);

    const std::string P = number(pressure);
    std::ostringstream s;
    s << std::setprecision(17);
    s << "# shearzone split cylinder for LAMMPS (GRANULAR package), written "
         "by `shearzone dem` with\n"
         "# Run/Engine = lammps (particles/README.md, \"LAMMPS as the "
         "engine\").\n"
         "#\n"
         "# Run it here, or on a cluster on N processes (any number of "
         "nodes), in this directory:\n"
         "#   mpirun -np N lmp -in in.lammps -log log.lammps\n"
         "# (on a batch system: srun lmp -in in.lammps -log log.lammps), "
         "then copy the directory back\n"
         "# and analyse it exactly as a native run:\n"
         "#   shearzone dem --import-lammps THIS_DIRECTORY --set "
         "Output/Directory=OUT\n"
         "# It writes log.lammps, series.txt, cg_series.txt, "
         "shear_start.dump, cg.dump,\n# final.dump and restart files.\n"
         "#\n"
         "# shearzone-deck n_free " << deck.n_free << " n_total "
      << deck.n_total << " transient_steps " << deck.transient_steps
      << " averaging_steps " << deck.averaging_steps << "\n\n"
      << cylinder_setup_commands(engine, n_types)
      << "\n# the radial servo: sigma_rr = sum over the wall of f.e_r / "
         "(2 pi R L), R the wall's\n# inner radius; after every step every "
         "position scaled about the axis by\n# 1 + dt g (sigma_rr - p) / p "
         "(fix deform of x and y with remap x)\n"
      << "compute prad all property/atom radius\n"
      << "variable rw atom sqrt(x*x+y*y)-c_prad\n"
      << "variable fr atom (fx*x+fy*y)/sqrt(x*x+y*y)\n"
      << "compute Rw wall reduce ave v_rw\n"
      << "compute Fw wall reduce sum v_fr\n"
      << "compute ke free ke\n"
      << "compute sa all stress/atom NULL pair\n"
      << "variable sigma equal c_Fw/(2*PI*c_Rw*" << cp.length << ")\n"
      << "variable ratio equal 1+" << dt * g << "*(v_sigma-" << P << ")/" << P
      << "\n"
      << "variable zero equal 0\n"
      << "variable L0 equal $(lx:%.17g)\n"
      << "variable dL equal lx*v_ratio-v_L0\n"
      << "thermo_style custom step time c_ke v_sigma c_Rw c_Fw lx\n"
      << "thermo_modify norm no\n"
      << "thermo " << std::max<unsigned int>(prm.output.sample_interval, 100)
      << "\n"
      << "\n# 1. compression at rest until sigma_rr is within 2 % of p and "
         "the kinetic energy\n# below 1e-6 p d^3 per sphere, after at least "
         "1/g (checked every 100 steps)\n"
      << "variable settled equal \"time > " << 1. / g << " && abs(v_sigma/" << P
      << "-1) < 0.02 && c_ke < " << ke_limit << "\"\n"
      << "fix settle all halt 100 v_settled == 1 error continue\n"
      << "fix servo all deform 1 x variable v_dL v_zero y variable v_dL "
         "v_zero remap x\n"
      << "fix series all print " << compress_print
      << " \"$(time:%.17g) compress 0 $(v_sigma/" << P
      << ":%.17g) $(c_Rw/" << pp.min_radius
      << ":%.17g) $(c_ke:%.17g)\" file series.txt screen no\n";
    if (prm.output.checkpoint_interval > 0)
      s << "restart " << prm.output.checkpoint_interval
        << " restart.a restart.b\n";
    s << "run " << compression_steps << "\n"
      << "if \"$(v_settled) == 0\" then \"print 'shearzone: unsettled sigma "
         "$(v_sigma/" << P << ":%.17g) kinetic_energy $(c_ke:%.17g)'\" "
         "\"quit\"\n"
      << "unfix settle\nunfix series\n"
      << "print \"shearzone: compressed step $(step) time $(time:%.17g) "
         "radius $(c_Rw:%.17g) sigma $(v_sigma:%.17g)\"\n"
      << "# (the wall radius now: a compute is current only until the next "
         "command that re-initialises)\n"
      << "variable Rc equal $(c_Rw:%.17g)\n"
      << "if \"$(time+" << shear_time << ") > " << prm.run.end_time
      << "\" then \"print 'shearzone: end_time needed $(time+" << shear_time
      << ":%.17g)'\" \"quit\"\n";
    if (cp.preparation == "first material")
      s << "\n# 2. the materials by the side of the interface at the "
           "compressed radius: material 0\n# (type 1) on the side of A = "
           "(-R, 0)\n"
        << "variable c0 equal " << cp.interface_offset << "*v_Rc\n"
        << "variable m0 atom \"(x*(" << n[0] << ")+y*(" << n[1]
        << ")-v_c0)*(" << side1 << ") >= 0\"\n"
        << "group side0 variable m0\n"
        << "group side1 subtract all side0\n"
        << "set group side0 type 1\nset group side1 type 2\n";
    s << "\n# 3. the wall halves along the axis, +V/2 above y = 0, -V/2 "
         "below\n"
      << "variable tstart equal $(time:%.17g)\n"
      << "write_restart compressed.restart\n"
      << "write_dump all custom shear_start.dump id type x y z vx vy vz omegax "
         "omegay omegaz fx fy fz radius modify sort id format float %.17g "
         "time yes\n"
      << "fix up wall_up move linear NULL NULL " << 0.5 * V << "\n"
      << "fix down wall_down move linear NULL NULL " << -0.5 * V << "\n"
      << "fix series all print " << prm.output.sample_interval
      << " \"$(time:%.17g) shear $((time-v_tstart)*" << V / d
      << ":%.17g) $(v_sigma/" << P << ":%.17g) $(c_Rw/" << pp.min_radius
      << ":%.17g) $(c_ke:%.17g)\" append series.txt screen no\n"
      << "variable L0 equal $(lx:%.17g)\n"
      << "run " << deck.transient_steps << "\n"
      << "print \"shearzone: transient step $(step) time $(time:%.17g)\"\n"
      << "\n# 4. the averaging window: the coarse-graining's samples (what it "
         "reads: the radii,\n# masses and groups are the data file's)\n"
      << "dump cg all custom " << cp.sample_interval
      << " cg.dump id x y z vx vy vz c_sa[1] c_sa[2] c_sa[3] c_sa[4] "
         "c_sa[5] c_sa[6]\n"
      << "dump_modify cg sort id format float %.17g time yes\n"
      << "fix cgseries all print " << cp.sample_interval
      << " \"$(step) $(c_Rw:%.17g) $(v_sigma:%.17g)\" file cg_series.txt "
         "screen no\n"
      << "variable L0 equal $(lx:%.17g)\n"
      << "run " << deck.averaging_steps << "\n"
      << "undump cg\n"
      << "write_dump all custom final.dump id type x y z vx vy vz omegax "
         "omegay omegaz fx fy fz radius mass modify sort id format float "
         "%.17g time yes\n"
      << "write_restart final.restart\n"
      << "print \"shearzone: finished step $(step) time $(time:%.17g)\"\n";
    write_file_atomically(dir + "/in.lammps", s.str());
    return deck;
  }

  CylinderDeck read_cylinder_deck(const std::string &dir)
  {
    std::ifstream in(dir + "/in.lammps");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("# shearzone-deck", 0) == 0)
        {
          std::istringstream s(line.substr(16));
          std::string k;
          CylinderDeck d;
          while (s >> k)
            {
              if (k == "n_free")
                s >> d.n_free;
              else if (k == "n_total")
                s >> d.n_total;
              else if (k == "transient_steps")
                s >> d.transient_steps;
              else if (k == "averaging_steps")
                s >> d.averaging_steps;
            }
          if (s.fail() && !s.eof())
            break;
          return d;
        }
    throw InputError("'" + dir + "' holds no split-cylinder deck of "
                     "shearzone (in.lammps with its '# shearzone-deck' "
                     "header). Fix: name the directory that `Run/Engine = "
                     "lammps` wrote (OUTPUT/lammps).");
  }
} // namespace shearzone::particles

namespace shearzone::particles
{
  std::string periodic_data_file(const Engine &engine,
                                 const unsigned int n_types,
                                 const bool velocities, const double vx_shift)
  {
    const Particles &p = engine.particles();
    const Box &box = engine.box();
    if (!(box.periodic[0] && box.periodic[1] && box.periodic[2]))
      throw InputError("A LAMMPS periodic data file needs a box periodic in "
                       "x, y and z. Fix: 'set Walls = none' in subsection "
                       "'Box'.");
    for (const auto g : p.group)
      if (g != 0)
        throw InputError("A LAMMPS periodic data file holds free spheres "
                         "only. Fix: 'set Walls = none' in subsection "
                         "'Box'.");
    for (const auto m : p.material)
      if (m >= n_types)
        throw InputError("A sphere of material " + std::to_string(m) +
                         " where the contact law has " +
                         std::to_string(n_types) +
                         " materials. Fix: one 'Contact/Friction' value per "
                         "material.");
    double tilt = box.offset;
    if (tilt > 0.5 * box.length.x)
      tilt -= box.length.x;
    std::ostringstream d;
    d << std::setprecision(17);
    d << "shearzone DEM state: " << p.size() << " spheres, t = "
      << engine.time() << " s\n\n"
      << p.size() << " atoms\n"
      << n_types << " atom types\n\n"
      << "0 " << box.length.x << " xlo xhi\n"
      << "0 " << box.length.y << " ylo yhi\n"
      << "0 " << box.length.z << " zlo zhi\n"
      << tilt << " 0 0 xy xz yz\n"
      << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double r = p.radius[i];
        const double rho = p.mass[i] / (4. / 3. * M_PI * r * r * r);
        d << p.id[i] + 1 << ' ' << p.material[i] + 1 << ' ' << 2. * r << ' '
          << rho << ' ' << p.x[i].x << ' ' << p.x[i].y << ' ' << p.x[i].z
          << '\n';
      }
    if (velocities)
      {
        d << "\nVelocities\n\n";
        for (std::size_t i = 0; i < p.size(); ++i)
          d << p.id[i] + 1 << ' ' << p.v[i].x + vx_shift << ' ' << p.v[i].y
            << ' ' << p.v[i].z << ' ' << p.w[i].x << ' ' << p.w[i].y << ' '
            << p.w[i].z << '\n';
      }
    return d.str();
  }

  std::string plane_shear_script(const Engine &engine,
                                 const PlaneShearDeck &deck)
  {
    const ContactModel &model = engine.model();
    const unsigned int n_types =
      static_cast<unsigned int>(model.parameters().friction.size());
    const double dt = engine.parameters().time_step;
    const double P = deck.pressure, g = deck.servo_rate;
    if (!(P > 0. && g >= 0. && deck.shear_rate >= 0. && deck.steps > 0 &&
          deck.sample_interval > 0))
      throw InputError("A plane-shear deck needs a pressure > 0, a servo "
                       "rate >= 0, a shear rate >= 0 and steps > 0 (given " +
                       number(P) + ", " + number(g) + ", " +
                       number(deck.shear_rate) + ", " +
                       std::to_string(deck.steps) + ").");
    double solid = 0.;
    for (const double r : engine.particles().radius)
      solid += 4. / 3. * M_PI * r * r * r;
    std::ostringstream s;
    s << std::setprecision(17)
      << "# shearzone: plane shear of a periodic box at controlled normal "
         "stress, one segment\n"
      << "units si\natom_style sphere\natom_modify map array\n"
      << "boundary p p p\ncomm_modify vel yes\n";
    if (deck.continues)
      s << "read_restart " << deck.restart_in << "\n";
    else
      s << "read_data system.data\n";
    s << "\n# the contact law per type pair (type = material + 1)\n"
      << "pair_style granular\n"
      << granular_pair_coefficients(model, n_types)
      << "neighbor " << engine.parameters().skin << " bin\n"
      << "neigh_modify delay 0 every 1 check yes\n"
      << "timestep " << dt << "\n"
      << "fix integrate all nve/sphere\n"
      << "\n# the stress of the last force evaluation, streaming profile "
         "removed; the servo\n# scales L_y by 1 + dt g (sigma_yy - p) / p "
         "after every step, the shear\n# tilts the box at the shear rate "
         "(one fix deform, remap v)\n"
      << "compute tdef all temp/deform\n"
      << "compute p all pressure tdef\n"
      << "fix stress all ave/time 1 1 1 c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] "
         "c_p[6]\n"
      << "variable ratio equal 1+" << dt * g << "*(f_stress[2]-" << P << ")/"
      << P << "\n"
      << "variable zero equal 0\n"
      << "variable L0 equal $(ly:%.17g)\n"
      << "variable dL equal ly*v_ratio-v_L0\n"
      << "fix shear all deform 1 xy erate " << deck.shear_rate
      << " y variable v_dL v_zero remap v flip yes\n"
      << "compute contacts all contact/atom\n"
      << "compute z all reduce ave c_contacts\n"
      << "variable ke atom 0.5*mass*((vx-" << deck.frame_velocity
      << ")^2+vy^2+vz^2)\n"
      << "compute ke all reduce sum v_ke\n"
      << "compute erot all erotate/sphere\n"
      << "variable step0 equal $(step)\n"
      << "variable strain equal " << deck.strain_before << "+(step-v_step0)*"
      << dt * deck.shear_rate << "\n"
      << "variable phi equal " << solid << "/vol\n"
      << "thermo_style custom step time f_stress[2] f_stress[4] c_z ly\n"
      << "thermo_modify norm no\n"
      << "thermo " << std::max<std::uint64_t>(deck.steps / 20, 1) << "\n"
      << "fix series all print " << deck.sample_interval
      << " \"$(time:%.17g) $(v_strain:%.17g) $(f_stress[1]:%.17g) "
         "$(f_stress[2]:%.17g) $(f_stress[3]:%.17g) $(f_stress[4]:%.17g) "
         "$(f_stress[5]:%.17g) $(f_stress[6]:%.17g) $(v_phi:%.17g) "
         "$(c_z:%.17g) $(ly:%.17g) $(c_ke:%.17g) "
         "$(0.5*(c_tdef[1]+c_tdef[2]+c_tdef[3]):%.17g) $(c_erot:%.17g)\" "
         "file "
      << deck.series << " screen no\n"
      << "run " << deck.steps << "\n"
      << "write_restart " << deck.restart_out << ".new\n"
      << "shell mv " << deck.restart_out << ".new " << deck.restart_out << "\n"
      << "print \"shearzone: finished\"\n";
    return s.str();
  }

  std::vector<PlaneShearRow> read_plane_shear_series(const std::string &file)
  {
    std::ifstream in(file);
    if (!in)
      throw NumericalFailure("The LAMMPS series '" + file +
                             "' is missing: the run ended before its first "
                             "row.");
    std::vector<PlaneShearRow> rows;
    std::string line;
    while (std::getline(in, line))
      {
        if (line.empty() || line[0] == '#')
          continue;
        std::istringstream l(line);
        PlaneShearRow r;
        l >> r.time >> r.strain;
        for (double &x : r.stress)
          l >> x;
        l >> r.volume_fraction >> r.coordination >> r.ly >> r.kinetic_energy >>
          r.fluctuating_kinetic_energy >> r.rotational_energy;
        bool finite = std::isfinite(r.time) && std::isfinite(r.strain) &&
                      std::isfinite(r.volume_fraction) &&
                      std::isfinite(r.coordination) && std::isfinite(r.ly) &&
                      std::isfinite(r.kinetic_energy) &&
                      std::isfinite(r.fluctuating_kinetic_energy) &&
                      std::isfinite(r.rotational_energy);
        for (const double x : r.stress)
          finite = finite && std::isfinite(x);
        if (l.fail() || !finite)
          throw NumericalFailure("A bad row in the LAMMPS series '" + file +
                                 "': " + line);
        rows.push_back(r);
      }
    return rows;
  }
} // namespace shearzone::particles
