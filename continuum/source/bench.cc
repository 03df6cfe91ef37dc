// `shearzone bench continuum`: error against run time and peak memory for
// the solver's strategies and for independent peers on the same scene.
#include <shearzone/common/csv.h>
#include <shearzone/common/files.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/common/process.h>
#include <shearzone/continuum/run.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace shearzone::continuum
{
  using nlohmann::json;
  namespace fs = std::filesystem;

  namespace
  {
    /// One point of the benchmark: a solver, its setting and how to run it.
    struct BenchCase
    {
      /// "shearzone Q1", "freefem-regularised", ...
      std::string solver;
      /// the resolution or setting, e.g. "cycles 4" or "h 0.025"
      std::string setting;
      /// lines appended to the scene for `shearzone run` (own solver), or
      /// empty for a peer
      std::string overrides;
      /// the peer's command line (without its output directory argument)
      std::vector<std::string> peer_command;
      /// MPI processes of an own run (more than one: through mpirun)
      unsigned int processes = 1;
      /// the nonlocal benchmark's reference (its finest case)
      bool reference = false;
    };

    /// What one case produced.
    struct BenchResult
    {
      ProcessResult process;
      /// time of the solver itself, from its summary (s)
      double solver_seconds = std::nan("");
      json summary;
      std::string status = "ok";
    };

    std::string read_text(const std::string &file)
    {
      std::ifstream in(file);
      if (!in)
        throw InputError("Cannot read the scene file '" + file +
                         "'. Fix: give an existing parameter file.");
      std::stringstream s;
      s << in.rdbuf();
      return s.str();
    }

    std::string self_executable()
    {
      std::error_code ec;
      const fs::path p = fs::read_symlink("/proc/self/exe", ec);
      return ec ? std::string("shearzone") : p.string();
    }

    /// The own solver's cases: polynomial degree p with increasing cycles,
    /// reporting the default estimate of the refraction point or the one
    /// named.
    std::vector<BenchCase> own_cases(const bool quick)
    {
      struct Family
      {
        unsigned int degree;
        std::vector<unsigned int> cycles;
        std::string estimate = "";
      };
      // Q3's raw centre line: at 1e-5 R and below from h = 5e-4 R on
      // (results/continuum-refinement-study, meshes.py), where the
      // extrapolation only adds the noise of the cycle before.
      const std::vector<Family> families =
        quick ? std::vector<Family>{{1, {4, 5}}, {2, {3, 4}}} :
                std::vector<Family>{{1, {3, 4, 5, 6, 7}},
                                    {2, {2, 3, 4, 5, 6}},
                                    {3, {1, 2, 3, 4, 5}},
                                    {3, {5, 6, 7}, "centre line"}};
      // the defaults (cycles chosen by the accuracy target), then fixed
      // numbers of cycles per degree, from about the cost of the peers'
      // cheapest runs to about the accuracy of their finest
      std::vector<BenchCase> cases = {
        {"shearzone default", "defaults", "", {}}};
      for (const Family &f : families)
        for (const unsigned int c : f.cycles)
          {
            std::ostringstream o;
            o << "subsection Mesh refinement\n  set Polynomial degree = "
              << f.degree << "\n  set Adaptive cycles = " << c
              << "\n  set Target angle accuracy = 0\n";
            if (!f.estimate.empty())
              o << "  set Refraction point estimate = " << f.estimate << "\n";
            o << "end\n";
            cases.push_back({"shearzone Q" + std::to_string(f.degree) +
                               (f.estimate.empty() ? "" : " " + f.estimate),
                             "cycles " + std::to_string(c),
                             o.str(),
                             {}});
          }
      return cases;
    }

    /**
     * The nonlocal model's cases: Q2 and Q3 with increasing adaptive
     * cycles, each with MUMPS and with GMRES and the field-split
     * BoomerAMG preconditioner (Nonlocal model/Linear solver), one on two
     * processes, and the reference, Q3 with more
     * cycles than its family's finest: the nonlocal zone has no exact
     * solution, and the cases' errors are their differences from it.
     * (Q1 is left out: its piecewise constant stress, mu = |grad psi|,
     * stalls Newton after the first refinement.)
     */
    std::vector<BenchCase> nonlocal_cases(const bool quick)
    {
      struct Family
      {
        unsigned int degree;
        std::vector<unsigned int> cycles;
      };
      const std::vector<Family> families =
        quick ? std::vector<Family>{{2, {0, 1}}, {3, {0, 1}}} :
                std::vector<Family>{{2, {0, 1, 2, 3, 4}}, {3, {0, 1, 2, 3}}};
      const auto overrides = [](const unsigned int degree, const unsigned int c,
                                const bool amg = false) {
        std::ostringstream o;
        o << "subsection Mesh refinement\n  set Polynomial degree = " << degree
          << "\n  set Adaptive cycles = " << c << "\n  set Maximum cycles = " << c
          << "\n  set Target angle accuracy = 0\nend\n";
        if (amg)
          o << "subsection Nonlocal model\n  set Linear solver = gmres-amg\nend\n";
        return o.str();
      };
      std::vector<BenchCase> cases = {{"shearzone default", "defaults", "", {}}};
      for (const bool amg : {false, true})
        for (const Family &f : families)
          for (const unsigned int c : f.cycles)
            cases.push_back({"shearzone Q" + std::to_string(f.degree) +
                               (amg ? " gmres-amg" : ""),
                             "cycles " + std::to_string(c),
                             overrides(f.degree, c, amg),
                             {}});
      // the same Q2 run on two processes (the parallel solver's cost)
      const unsigned int c2 = quick ? 1 : 3;
      cases.push_back({"shearzone Q2 2 processes", "cycles " + std::to_string(c2),
                       overrides(2, c2), {}, 2});
      const unsigned int degree = quick ? 2 : 3, c = quick ? 3 : 5;
      cases.push_back({"shearzone Q" + std::to_string(degree) + " reference",
                       "cycles " + std::to_string(c), overrides(degree, c), {}, 1,
                       true});
      return cases;
    }

    /// A case's family: its solver and the words of its setting without
    /// the numbers ("h 0.025, eps 0.0001" and "h 0.0125, eps 0.0001" are
    /// one family, "h 0.05, adapt 2, eps 0.01" another).
    std::string family_of(const BenchCase &c)
    {
      std::string f = c.solver + ':';
      std::istringstream words(c.setting);
      for (std::string w; words >> w;)
        {
          if (!w.empty() && w.back() == ',')
            w.pop_back();
          char *end = nullptr;
          std::strtod(w.c_str(), &end);
          if (w.empty() || *end != '\0')
            f += ' ' + w;
        }
      return f;
    }
  } // namespace

  double bench_time_to_go(const std::vector<std::string> &families,
                          const std::vector<double> &seconds)
  {
    const std::size_t done = std::min(seconds.size(), families.size());
    if (done == 0)
      return std::nan("");
    double mean = 0.;
    for (std::size_t i = 0; i < done; ++i)
      mean += seconds[i] / done;
    // per family: the last case's time and the growth from one case to
    // the next (2 until a family has two cases: one more cycle or a
    // halved h costs at least twice as much)
    std::map<std::string, std::pair<double, double>> last;
    for (std::size_t i = 0; i < done; ++i)
      {
        const auto it = last.find(families[i]);
        const double growth =
          it == last.end() || !(it->second.first > 0.) ?
            2. :
            std::clamp(seconds[i] / it->second.first, 1., 10.);
        last[families[i]] = {seconds[i], growth};
      }
    double to_go = 0.;
    for (std::size_t i = done; i < families.size(); ++i)
      {
        const auto it = last.find(families[i]);
        if (it == last.end())
          {
            to_go += mean;
            last[families[i]] = {mean, 2.};
          }
        else
          {
            it->second.first *= it->second.second;
            to_go += it->second.first;
          }
      }
    return to_go;
  }

  namespace
  {
    /// The full path of @p program in PATH, or "" if it is not there.
    std::string find_in_path(const std::string &program)
    {
      const char *path = std::getenv("PATH");
      std::stringstream dirs(path ? path : "");
      for (std::string d; std::getline(dirs, d, ':');)
        {
          const fs::path candidate = fs::path(d.empty() ? "." : d) / program;
          if (access(candidate.c_str(), X_OK) == 0)
            return candidate.string();
        }
      return "";
    }

    /**
     * The peers' cases (continuum/bench/README.md): the FreeFem++ program
     * of the same regularised problem, uniform and with anisotropic mesh
     * adaptation, and the Rheolef ALG2 program of the unregularised
     * problem, with r = 0.2 h. A peer that is not installed is skipped
     * with a note.
     */
    std::vector<BenchCase> peer_cases(const bool quick,
                                      const RunParameters &params,
                                      std::vector<std::string> &notes)
    {
      std::vector<BenchCase> cases;
      if (!params.loading.quasi_static)
        {
          notes.push_back("peers skipped: they solve the quasi-static "
                          "problem only");
          return cases;
        }
      const auto num = [](const double x) {
        std::ostringstream o;
        o << std::setprecision(12) << x;
        return o.str();
      };
      const std::vector<std::string> scene = {
        "-alpha",  num(params.geometry.interface_angle_deg),
        "-offset", num(params.geometry.interface_offset / params.geometry.radius),
        "-mu1",    num(params.material[0].law.static_friction()),
        "-mu2",    num(params.material[1].law.static_friction())};
      const auto with_scene = [&](std::vector<std::string> a) {
        a.insert(a.end(), scene.begin(), scene.end());
        return a;
      };

      const std::string freefem = find_in_path("FreeFem++-nw");
      const std::string edp =
        data_directory() + "/bench/antiplane_regularised.edp";
      if (freefem.empty())
        notes.push_back("FreeFem++ peer skipped: FreeFem++-nw not found "
                        "(apt-get install freefem++)");
      else
        {
          // Its Newton (exact Hessian, no dual variable) does not converge
          // after mesh adaptation at eps below 1e-2 V/R within 200
          // iterations: adaptive runs at 1e-2, and one at the scene's eps
          // to show it.
          struct FF
          {
            std::string h;
            unsigned int adapt;
            double eps;
          };
          const double eps = params.solver.final_regularisation;
          const std::vector<FF> settings =
            quick ? std::vector<FF>{{"0.05", 0, eps}, {"0.05", 2, 1e-2}} :
                    std::vector<FF>{{"0.05", 0, eps},   {"0.025", 0, eps},
                                    {"0.0125", 0, eps}, {"0.05", 2, eps},
                                    {"0.05", 2, 1e-2},  {"0.05", 4, 1e-2},
                                    {"0.05", 6, 1e-2}};
          for (const FF &f : settings)
            cases.push_back(
              {"freefem-regularised",
               "h " + f.h +
                 (f.adapt ? ", adapt " + std::to_string(f.adapt) : "") +
                 ", eps " + num(f.eps),
               "",
               with_scene({freefem, "-nw", "-v", "0", edp, "-h", f.h,
                           "-adapt", std::to_string(f.adapt), "-epsfinal",
                           num(f.eps)})});
        }

      const std::string alg2 =
        (fs::path(self_executable()).parent_path() / "antiplane_alg2").string();
      if (access(alg2.c_str(), X_OK) != 0)
        notes.push_back("Rheolef peer skipped: " + alg2 +
                        " not built (apt-get install rheolef librheolef-dev, "
                        "then configure again)");
      else
        {
          const std::vector<std::pair<std::string, std::string>> settings =
            quick ? std::vector<std::pair<std::string, std::string>>{
                      {"0.05", "0.01"}} :
                    std::vector<std::pair<std::string, std::string>>{
                      {"0.05", "0.01"}, {"0.025", "0.005"}, {"0.0125", "0.0025"}};
          for (const auto &[h, r] : settings)
            cases.push_back({"rheolef-alg2",
                             "h " + h + ", r " + r,
                             "",
                             with_scene({alg2, "-h", h, "-r", r})});
        }
      return cases;
    }

    double number_or_nan(const json &j, const std::string &key)
    {
      return j.is_object() && j.contains(key) && j[key].is_number() ?
               j[key].get<double>() :
               std::nan("");
    }

    BenchResult run_own(const BenchCase &c,
                        const std::string &scene,
                        const std::string &dir)
    {
      const std::string run_dir = dir + "/run";
      const std::string prm = dir + "/scene.prm";
      write_file_atomically(prm,
                            scene + "\n" + c.overrides +
                              "subsection Output\n  set Directory = " +
                              run_dir +
                              "\n  set Verbosity = 0\n  set Write fields = "
                              "false\n  set Write image = false\nend\n");
      BenchResult r;
      std::vector<std::string> argv = {self_executable(), "run", prm};
      if (c.processes > 1)
        {
          const std::string mpirun = find_in_path("mpirun");
          if (mpirun.empty())
            {
              r.status = "skipped: mpirun not found (apt-get install openmpi-bin)";
              return r;
            }
          argv.insert(argv.begin(), {mpirun, "-np", std::to_string(c.processes)});
        }
      r.process = c.processes > 1 ?
                    run_process(argv, dir + "/log.txt", mpi_launcher_options()) :
                    run_process(argv, dir + "/log.txt");
      if (!r.process.ok())
        {
          r.status = "failed (exit " + std::to_string(r.process.exit_code) +
                     ", see " + dir + "/log.txt)";
          return r;
        }
      std::ifstream in(run_dir + "/summary.json");
      r.summary = json::parse(in);
      r.solver_seconds = number_or_nan(r.summary, "wall_seconds");
      return r;
    }

    /// Run a peer, then measure its P1 solution as shearzone measures its
    /// own (continuum/bench/measure_p1.py) against @p exact_file.
    BenchResult run_peer(const BenchCase &c,
                         const std::string &exact_file,
                         const std::string &dir)
    {
      const std::string run_dir = dir + "/run";
      std::vector<std::string> argv = c.peer_command;
      argv.push_back("-out");
      argv.push_back(run_dir);
      BenchResult r;
      r.process = c.processes > 1 ?
                    run_process(argv, dir + "/log.txt", mpi_launcher_options()) :
                    run_process(argv, dir + "/log.txt");
      if (!r.process.ok())
        {
          r.status = "failed (exit " + std::to_string(r.process.exit_code) +
                     ", see " + dir + "/log.txt)";
          return r;
        }
      const std::string python = python_interpreter();
      if (!run_process({python,
                        data_directory() + "/bench/measure_p1.py",
                        run_dir,
                        exact_file},
                       dir + "/measure.txt")
             .ok())
        {
          r.status = "measurement failed (see " + dir + "/measure.txt)";
          return r;
        }
      std::ifstream in(run_dir + "/summary.json");
      r.summary = json::parse(in);
      if (r.summary.contains("peer"))
        r.solver_seconds = number_or_nan(r.summary["peer"], "solve_seconds");
      return r;
    }

    /// The errors of a case in bench.csv (keys of summary.json's errors).
    const std::vector<std::string> error_keys = {"phi1_deg",
                                                 "phi2_deg",
                                                 "refraction_point_over_R",
                                                 "zero_crossing_over_R",
                                                 "u_l1",
                                                 "dissipation_relative",
                                                 "zone_width_relative"};

    /// The error of an angle by the paper's definition (largest shear
    /// rate): shearzone reports it beside its reported estimate; the peers'
    /// phi1, phi2 are that definition already.
    double largest_shear_rate_error(const json &errors, const std::string &angle)
    {
      const std::string key = "largest_shear_rate_" + angle;
      return number_or_nan(errors, errors.contains(key) ? key : angle);
    }

    /// The columns of bench.csv.
    std::vector<std::string> csv_columns()
    {
      std::vector<std::string> c = {"solver",         "setting",
                                    "processes",      "cells",
                                    "dofs",           "newton_iterations",
                                    "linear_iterations",
                                    "wall_seconds",   "solver_seconds",
                                    "cpu_seconds",    "peak_memory_mib"};
      for (const std::string &k : error_keys)
        c.push_back("error_" + k);
      c.insert(c.end(), {"error_largest_shear_rate_phi1_deg",
                         "error_largest_shear_rate_phi2_deg", "status"});
      return c;
    }

    /// A case's row of bench.csv.
    std::vector<CsvCell> csv_row(const BenchCase &c, const BenchResult &r)
    {
      std::vector<CsvCell> row = {c.solver,
                                  c.setting,
                                  static_cast<long long>(c.processes),
                                  number_or_nan(r.summary, "cells"),
                                  number_or_nan(r.summary, "dofs"),
                                  number_or_nan(r.summary, "newton_iterations"),
                                  r.summary.is_object() && r.summary.contains("nonlocal") ?
                                    number_or_nan(r.summary["nonlocal"], "linear_iterations") :
                                    std::nan(""),
                                  r.process.wall_seconds,
                                  r.solver_seconds,
                                  r.process.cpu_seconds,
                                  r.process.peak_memory_mib};
      const json errors = r.summary.is_object() ?
                            r.summary.value(errors_key(true), json::object()) :
                            json::object();
      for (const std::string &k : error_keys)
        row.push_back(number_or_nan(errors, k));
      row.insert(row.end(), {largest_shear_rate_error(errors, "phi1_deg"),
                             largest_shear_rate_error(errors, "phi2_deg"),
                             r.status});
      return row;
    }

    void print_row(const BenchCase &c, const BenchResult &r)
    {
      const json errors = r.summary.is_object() ?
                            r.summary.value(errors_key(true), json::object()) :
                            json::object();
      std::cout << std::left << std::setw(26) << c.solver << std::setw(27)
                << c.setting << std::right << std::fixed << std::setw(8)
                << std::setprecision(0) << number_or_nan(r.summary, "cells")
                << std::setw(8) << std::setprecision(2)
                << r.process.wall_seconds << std::setw(8) << r.solver_seconds
                << std::setw(8) << r.process.cpu_seconds << std::setw(7)
                << std::setprecision(0) << r.process.peak_memory_mib
                << std::setprecision(3) << std::setw(9)
                << number_or_nan(errors, "phi1_deg") << std::setw(9)
                << number_or_nan(errors, "phi2_deg") << std::scientific
                << std::setprecision(1) << std::setw(9)
                << number_or_nan(errors, "refraction_point_over_R")
                << std::setw(9) << number_or_nan(errors, "u_l1")
                << std::fixed << std::setprecision(3) << std::setw(9)
                << largest_shear_rate_error(errors, "phi1_deg")
                << std::setw(9) << largest_shear_rate_error(errors, "phi2_deg")
                << std::defaultfloat << "  " << r.status << std::endl;
    }
    /// The largest |relative difference| of the zone widths at the
    /// stations of two summaries (NaN where neither has one).
    double width_difference(const json &a, const json &b)
    {
      double worst = std::nan("");
      if (!a.is_object() || !b.is_object())
        return worst;
      for (const char *m : {"material1", "material2"})
        if (a.contains(m) && b.contains(m))
          for (std::size_t k = 0; k < std::min(a[m].size(), b[m].size()); ++k)
            {
              const json &x = a[m][k]["width"], &y = b[m][k]["width"];
              if (x.is_number() && y.is_number() && y.get<double>() > 0.)
                {
                  const double d = std::abs(x.get<double>() / y.get<double>() - 1.);
                  worst = std::isnan(worst) ? d : std::max(worst, d);
                }
            }
      return worst;
    }

    /// A nonlocal case's differences from the reference, under the keys
    /// of the errors of bench.csv (the refraction point's over R; the
    /// zone widths' largest relative difference as u_l1's column is not
    /// defined without an exact field, and stays NaN).
    json nonlocal_differences(const json &s, const json &ref, const RunParameters &p)
    {
      json e;
      for (const char *k : {"phi1_deg", "phi2_deg"})
        {
          e[k] = number_or_nan(s, k) - number_or_nan(ref, k);
          e[std::string("largest_shear_rate_") + k] =
            number_or_nan(s, std::string("largest_shear_rate_") + k) -
            number_or_nan(ref, std::string("largest_shear_rate_") + k);
        }
      const json &x = s.value("refraction_point", json()), &y =
        ref.value("refraction_point", json());
      e["refraction_point_over_R"] =
        x.is_array() && y.is_array() ?
          std::hypot(x[0].get<double>() - y[0].get<double>(),
                     x[1].get<double>() - y[1].get<double>()) /
            p.geometry.radius :
          std::nan("");
      e["zone_width_relative"] = width_difference(
        s.value("zone_width_over_d", json()), ref.value("zone_width_over_d", json()));
      return e;
    }

    /// A nonlocal case's line: cells, times, Newton iterations, the
    /// angles, and with @p ref their differences from the reference's.
    void print_nonlocal_row(const BenchCase &c, const BenchResult &r,
                            const BenchResult *ref)
    {
      std::cout << std::left << std::setw(28) << c.solver << std::setw(11)
                << c.setting << std::right << std::fixed << std::setw(8)
                << std::setprecision(0) << number_or_nan(r.summary, "cells")
                << std::setw(8) << std::setprecision(2) << r.process.wall_seconds
                << std::setw(8) << r.solver_seconds << std::setw(7)
                << std::setprecision(0) << number_or_nan(r.summary, "newton_iterations")
                << std::setprecision(4) << std::setw(10)
                << number_or_nan(r.summary, "phi1_deg") << std::setw(10)
                << number_or_nan(r.summary, "phi2_deg");
      if (ref && r.summary.is_object())
        {
          const json e = r.summary.value(errors_key(true), json::object());
          std::cout << std::setw(10) << number_or_nan(e, "phi1_deg") << std::setw(10)
                    << number_or_nan(e, "phi2_deg") << std::scientific
                    << std::setprecision(1) << std::setw(9)
                    << number_or_nan(e, "refraction_point_over_R") << std::fixed
                    << std::setprecision(3) << std::setw(8)
                    << number_or_nan(e, "zone_width_relative");
        }
      std::cout << std::defaultfloat << "  " << r.status << std::endl;
    }
  } // namespace

  int bench_command(const BenchOptions &options, MPI_Comm comm)
  {
    int n_processes = 1;
    MPI_Comm_size(comm, &n_processes);
    const std::string scene_file =
      options.scene.empty() ? data_directory() + "/scenes/continuum/default.prm" :
                              options.scene;
    const std::string &output = options.output;
    const bool quick = options.quick;
    if (n_processes != 1)
      {
        std::cerr << "shearzone bench: run it as one process (each case is "
                     "timed on one core); it starts its runs itself.\n";
        return bad_input;
      }

    return report_errors("bench continuum", comm, [&]() -> int {
        std::string scene = read_text(scene_file);
        dealii::ParameterHandler prm;
        RunParameters params;
        read_parameters(scene, prm, params, true, options.overrides);
        if (!options.overrides.empty())
          {
            // the cases run the scene with the overrides in it
            std::ostringstream text;
            prm.print_parameters(text, dealii::ParameterHandler::PRM);
            scene = text.str();
          }
        StagedDirectory dir(output, MPI_COMM_SELF);
        const bool nonlocal = params.loading.nonlocal;
        std::vector<BenchCase> cases =
          nonlocal ? nonlocal_cases(quick) : own_cases(quick);
        std::vector<std::string> notes;
        if (nonlocal)
          notes.push_back("the nonlocal model: no exact solution and no peer; "
                          "the errors are the differences from the reference "
                          "case (the finest, run last), linear solver MUMPS");
        else
          for (BenchCase &c : peer_cases(quick, params, notes))
            cases.push_back(std::move(c));
        for (const std::string &n : notes)
          std::cout << "note: " << n << '\n';

        if (nonlocal)
          std::cout << "shearzone bench continuum: " << cases.size()
                    << " cases of " << scene_file
                    << " (the nonlocal model), one process each but where "
                       "named\n\n"
                    << std::left << std::setw(28) << "solver" << std::setw(11)
                    << "setting" << std::right << std::setw(8) << "cells"
                    << std::setw(8) << "wall_s" << std::setw(8) << "solve_s"
                    << std::setw(7) << "Newton" << std::setw(10) << "phi1"
                    << std::setw(10) << "phi2" << std::setw(10) << "dphi1"
                    << std::setw(10) << "dphi2" << std::setw(9) << "point/R"
                    << std::setw(8) << "width"
                    << "\n(phi1, phi2: the centre line; dphi1, dphi2, point/R, "
                       "width: differences from the reference, width the "
                       "largest relative one of the zone widths at the "
                       "stations)"
                    << std::endl;
        else
        std::cout << "shearzone bench continuum: " << cases.size()
                  << " cases of " << scene_file << ", one process each\n\n"
                  << std::left << std::setw(26) << "solver" << std::setw(27)
                  << "setting" << std::right << std::setw(8) << "cells"
                  << std::setw(8) << "wall_s" << std::setw(8) << "solve_s"
                  << std::setw(8) << "cpu_s" << std::setw(7) << "MiB"
                  << std::setw(9) << "dphi1" << std::setw(9) << "dphi2"
                  << std::setw(9) << "point/R" << std::setw(9) << "L1(u)"
                  << std::setw(9) << "lsr1" << std::setw(9) << "lsr2"
                  << "\n(dphi1, dphi2, point/R: errors of the reported "
                     "refraction point, shearzone's extrapolated centre "
                     "line by default; lsr1, lsr2: phi1, phi2 errors by the "
                     "largest shear rate on the last mesh, the peers' own "
                     "definition)"
                  << std::endl;
        write_file_atomically(dir.path() + "/revision.txt", revision() + "\n");
        write_file_atomically(dir.path() + "/scene.prm", scene);
        CsvWriter csv(csv_columns());
        double elapsed = 0.;
        std::vector<double> case_seconds;
        std::vector<std::string> families;
        for (const BenchCase &c : cases)
          families.push_back(family_of(c));
        std::string exact_file;
        std::vector<BenchResult> results;
        for (std::size_t i = 0; i < cases.size(); ++i)
          {
            const std::string case_dir =
              dir.path() + "/case_" + std::to_string(i);
            fs::create_directories(case_dir);
            BenchResult r;
            if (cases[i].peer_command.empty())
              r = run_own(cases[i], scene, case_dir);
            else if (exact_file.empty())
              r.status = "skipped: no own run gave the exact reference";
            else
              r = run_peer(cases[i], exact_file, case_dir);
            // the peers are measured against the reference of the scene
            if (exact_file.empty() && r.summary.is_object() &&
                r.summary.contains("exact"))
              {
                exact_file = dir.path() + "/exact.json";
                write_file_atomically(exact_file, r.summary["exact"].dump(1));
              }
            elapsed += r.process.wall_seconds;
            case_seconds.push_back(r.process.wall_seconds);
            if (nonlocal)
              print_nonlocal_row(cases[i], r, nullptr);
            else
              {
                print_row(cases[i], r);
                csv.add_row(csv_row(cases[i], r));
              }
            results.push_back(std::move(r));
            if (i + 1 < cases.size())
              std::cout << "    [" << i + 1 << "/" << cases.size()
                        << " cases, " << std::fixed << std::setprecision(0)
                        << elapsed << " s so far, roughly "
                        << bench_time_to_go(families, case_seconds)
                        << " s to go]" << std::defaultfloat << std::endl;
          }
        if (nonlocal)
          {
            // the differences from the reference, the last case
            const BenchResult &ref = results.back();
            if (!ref.summary.is_object())
              throw NumericalFailure("shearzone bench: the nonlocal reference "
                                     "case failed (" + ref.status + ").");
            std::cout << "\ndifferences from the reference ("
                      << cases.back().solver << ", " << cases.back().setting
                      << "):" << std::endl;
            for (std::size_t i = 0; i < cases.size(); ++i)
              {
                BenchResult &r = results[i];
                if (r.summary.is_object() && !cases[i].reference)
                  r.summary[errors_key(true)] =
                    nonlocal_differences(r.summary, ref.summary, params);
                print_nonlocal_row(cases[i], r, &ref);
                csv.add_row(csv_row(cases[i], r));
              }
          }
        std::cout << "\ntotal " << std::fixed << std::setprecision(1)
                  << elapsed << " s" << std::defaultfloat << std::endl;
        csv.write(dir.path() + "/bench.csv");
        draw_with_script("plot_bench.py", dir.path());
        dir.commit();
        std::cout << "wrote " << output << "/bench.csv and bench.png\n";
        return success;
    });
  }
} // namespace shearzone::continuum
