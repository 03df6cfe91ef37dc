#include <shearzone/calibration/campaign.h>
#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/common/process.h>
#include <shearzone/rheology/calibration_table.h>
#include <shearzone/validation/report.h>
#include <shearzone/validation/validate.h>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace shearzone::validation
{
  using nlohmann::json;
  namespace fs = std::filesystem;

  namespace
  {
    std::atomic<bool> stop_requested{false};

    extern "C" void validate_request_stop(int)
    {
      stop_requested.store(true);
    }

    std::string read_text(const std::string &file)
    {
      std::ifstream in(file);
      std::ostringstream o;
      o << in.rdbuf();
      return o.str();
    }

    std::string minutes(const double seconds)
    {
      std::ostringstream o;
      o << std::fixed << std::setprecision(seconds < 600. ? 1 : 0)
        << seconds / 60. << " min";
      return o.str();
    }

    /// What exists of a DEM run.
    enum class RunState
    {
      finished,
      interrupted,
      missing
    };

    /// The value of ENTRY in a parameter file (its first "set ENTRY ="
    /// line), empty if absent.
    std::string parameter_of(const std::string &file, const std::string &entry)
    {
      std::ifstream in(file);
      std::string line;
      while (std::getline(in, line))
        {
          const auto a = line.find_first_not_of(" \t");
          if (a == std::string::npos || line.compare(a, 4, "set ") != 0)
            continue;
          const auto eq = line.find('=', a);
          if (eq == std::string::npos)
            continue;
          std::string name = line.substr(a + 4, eq - a - 4);
          name.erase(name.find_last_not_of(" \t") + 1);
          if (name != entry)
            continue;
          std::string value = line.substr(eq + 1);
          const auto hash = value.find('#');
          if (hash != std::string::npos)
            value.erase(hash);
          value.erase(0, value.find_first_not_of(" \t"));
          value.erase(value.find_last_not_of(" \t") + 1);
          return value;
        }
      return "";
    }

    /// A run's state and, if it exists, its summary; throws InputError if
    /// runs/NAME holds a run of other parameters.
    RunState run_state(const Campaign &c, const RunSpec &r, json *summary)
    {
      const std::string dir = c.run_directory(r);
      if (fs::is_regular_file(dir + "/summary.json"))
        {
          std::ifstream in(dir + "/summary.json");
          json s;
          try
            {
              s = json::parse(in);
            }
          catch (const std::exception &e)
            {
              throw InputError("'" + dir + "/summary.json' is not valid JSON (" +
                               e.what() + "). Fix: remove the directory '" +
                               dir + "'; the run is then repeated.");
            }
          // the run's physics against the campaign's
          std::vector<std::string> wrong;
          const auto close = [](const double a, const double b) {
            return std::abs(a - b) <= 1e-9 * std::max(1., std::abs(b));
          };
          const auto fr = s.value("frictions", std::vector<double>{});
          if (fr.size() != 2 || !close(fr[0], r.system.mu1) ||
              !close(fr[1], r.system.mu2))
            wrong.push_back("frictions");
          if (!close(s.value("interface_angle_deg", -1.), r.alpha_deg))
            wrong.push_back("interface angle");
          if (!close(s.value("interface_offset_over_R", -9.), r.offset_over_R))
            wrong.push_back("interface offset");
          if (!close(s.value("length_over_Rmin", -1.), r.length))
            wrong.push_back("length");
          if (s.value("spheres", 0u) != r.spheres(c.dem))
            wrong.push_back("spheres");
          if (!close(s.value("wall_speed", -1.), r.wall_speed(c.dem)))
            wrong.push_back("wall speed");
          if (!close(s.value("averaged_wall_displacement_over_d", -1.),
                     r.averaging))
            wrong.push_back("averaging window");
          if (parameter_of(dir + "/parameters.prm", "Friction mixing") !=
              r.mixing)
            wrong.push_back("friction mixing");
          // runs from before these entries existed had the defaults
          if (s.value("wall_roughness", std::string("random")) !=
              r.wall_roughness)
            wrong.push_back("wall roughness");
          if (s.value("preparation", std::string("first material")) !=
              r.preparation)
            wrong.push_back("preparation");
          if (!wrong.empty())
            {
              std::string w;
              for (const auto &x : wrong)
                w += (w.empty() ? "" : ", ") + x;
              throw InputError("The run '" + dir + "' holds a run whose " + w +
                               " differ from the campaign's run '" + r.name() +
                               "'. Fix: move that directory away (it is then "
                               "run anew), or correct the campaign file.");
            }
          if (summary)
            *summary = s;
          return RunState::finished;
        }
      return fs::is_regular_file(dir + ".checkpoint") ? RunState::interrupted :
                                                        RunState::missing;
    }

    /// The fraction of the wall displacement an interrupted run reached,
    /// from the last progress line of its log.
    double progress_of(const std::string &log)
    {
      std::ifstream in(log);
      std::string line;
      double f = 0.;
      while (std::getline(in, line))
        {
          const auto open = line.find(" d of "), pct = line.find("%)");
          if (line.rfind("dem: wall displacement", 0) == 0 &&
              open != std::string::npos && pct != std::string::npos)
            {
              const auto p = line.rfind('(', pct);
              if (p != std::string::npos)
                f = std::atof(line.substr(p + 1, pct - p - 1).c_str()) / 100.;
            }
        }
      return std::clamp(f, 0., 1.);
    }

    /// Whether the run of this log finished its compression (or read it).
    bool compressed_in(const std::string &log)
    {
      std::ifstream in(log);
      std::string line;
      while (std::getline(in, line))
        if (line.rfind("dem: compressed to p", 0) == 0)
          return true;
      return false;
    }

    /// The cost model of a DEM run: its particle-steps (free and wall
    /// spheres) for the shear and, where no compressed state exists yet,
    /// the compression.
    struct Cost
    {
      double shear = 0., compression = 0.;
      double total() const { return shear + compression; }
    };

    Cost dem_cost(const Campaign &c, const RunSpec &r, const double done,
                  const bool compress, const double compression_ti)
    {
      const DemSettings &dem = c.dem;
      const double m_min = dem.density * 4. / 3. * M_PI * std::pow(dem.min_radius, 3);
      const double k = dem.stiffness * dem.pressure * dem.diameter();
      const double dt = M_PI * std::sqrt(0.5 * m_min / k) / 50.;
      // wall spheres: about 0.1 of the free ones at R = 40, L = 20 r_min
      const double n = r.spheres(dem) * (1. + 4. / r.radius);
      Cost cost;
      cost.shear = n * (1. - done) * (r.transient + r.averaging) *
                   dem.diameter() / r.wall_speed(dem) / dt;
      if (compress)
        cost.compression = n * compression_ti * dem.inertial_time() / dt;
      return cost;
    }

    std::string self_executable()
    {
      std::error_code ec;
      const auto p = fs::read_symlink("/proc/self/exe", ec);
      return ec ? std::string("shearzone") : p.string();
    }

    /// A calibration point the campaign needs: material mu at I.
    struct NeededPoint
    {
      double mu = 0., inertial_number = 0.;
      std::string why;
    };

    std::string number(const double x)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.3g", x);
      return b;
    }

    /// Points where a material is missing from the table or an inertial
    /// number lies outside its measured points (I_zone where the run
    /// finished, else the target): one beyond the measured range on the
    /// missing side.
    std::vector<NeededPoint>
    needed_calibration(const Campaign &c,
                       const std::map<std::string, json> &summaries)
    {
      std::vector<NeededPoint> out;
      rheology::CalibrationTable table;
      if (fs::is_regular_file(c.table))
        table = rheology::CalibrationTable::read(c.table);
      std::set<std::pair<double, double>> seen;
      const auto need = [&](const double mu, const double I,
                            const std::string &why) {
        if (seen.insert({mu, I}).second)
          out.push_back({mu, I, why});
      };
      for (const RunSpec &r : c.runs)
        {
          const auto it = summaries.find(r.name());
          const double I = it != summaries.end() ?
                             it->second.value("I_zone", r.inertial_number) :
                             r.inertial_number;
          for (const double mu : {r.system.mu1, r.system.mu2})
            {
              const auto m =
                std::find_if(table.materials.begin(), table.materials.end(),
                             [&](const auto &x) { return std::abs(x.mu - mu) < 1e-9; });
              if (m == table.materials.end())
                {
                  for (const double Ik : {0.003, 0.01, 0.03, 0.1})
                    need(mu, Ik, "material not in the table");
                  continue;
                }
              // the range of measured points, with a margin of 2 % for the
              // table's rounding
              if (I < 0.98 * m->I_min)
                need(mu, std::stod(number(I / 2.)),
                     "I = " + number(I) + " below the measured points of " +
                       r.name());
              else if (I > 1.02 * m->I_max)
                need(mu, std::stod(number(std::min(2. * I, 0.3))),
                     "I = " + number(I) + " above the measured points of " +
                       r.name());
            }
        }
      return out;
    }

    /// Run the calibration points through the calibration campaign.
    int run_calibration(const Campaign &c, const std::vector<NeededPoint> &need)
    {
      ParameterFileInput in;
      in.file = c.calibration_campaign;
      auto cp = calibration::read_campaign(in.file);
      std::string added;
      for (const auto &n : need)
        {
          calibration::PlaneShearParameters p = cp.point;
          p.friction = n.mu;
          p.inertial_number = n.inertial_number;
          cp.additional.push_back(p);
          added += (added.empty() ? "" : "; ") + std::string("mu=") +
                   number(n.mu) + " I=" + number(n.inertial_number);
        }
      std::cout << "validate: calibration points " << added << " through '"
                << c.calibration_campaign
                << "' (add them to its 'Additional points' so that its own "
                   "report keeps them)"
                << std::endl;
      const int rc = calibration::run_campaign(cp);
      const std::string table = cp.directory + "/mu_eff.csv";
      if (rc == 0 && fs::absolute(table) != fs::absolute(c.table))
        std::cout << "validate: warning: the calibration campaign writes '"
                  << table << "', not 'Calibration/Table' = '" << c.table
                  << "'" << std::endl;
      return rc;
    }

    /// Whether the solve of @p model for the finished run @p r exists with
    /// the parameter file the campaign would write now (@p text).
    bool solve_is_current(const Campaign &c, const RunSpec &r,
                          const std::string &model, const std::string &text)
    {
      const std::string base = c.run_directory(r) + "." + model;
      return fs::is_regular_file(base + "/summary.json") &&
             fs::is_regular_file(base + ".prm") && read_text(base + ".prm") == text;
    }

    /// Wall seconds of @p cost particle-steps at @p speed per run, @p jobs
    /// of the @p runs at a time.
    double wall_estimate(const double cost, const double speed,
                         const unsigned int jobs, const std::size_t runs)
    {
      const std::size_t parallel =
        std::max<std::size_t>(1, std::min<std::size_t>(jobs, runs));
      return cost / speed / parallel;
    }

    /// The continuum solves of a finished run: each model's parameter
    /// file, solved again only where it changed (a new calibration, a new
    /// run). Counts the solves done and failed; false if stopped.
    bool solve_models(const Campaign &c, const RunSpec &r, const json &summary,
                      const std::string &self, std::size_t &solved,
                      std::size_t &failed)
    {
      for (const std::string &m : c.models)
        {
          if (stop_requested.load())
            return false;
          const std::string base = c.run_directory(r) + "." + m;
          const std::string text =
            model_parameter_file(c, r, summary.dump(), m);
          if (solve_is_current(c, r, m, text))
            continue;
          write_file_atomically(base + ".prm", text);
          ProcessOptions po;
          po.stop = &stop_requested;
          const ProcessResult res =
            run_process({self, "run", base + ".prm"}, base + ".log", po);
          if (!res.ok())
            {
              ++failed;
              std::cout << "validate: [" << r.name() << "] the " << m
                        << " solve failed with exit code " << res.exit_code
                        << " (see " << base << ".log)" << std::endl;
            }
          else
            ++solved;
        }
      return true;
    }

    /// A DEM run to do.
    struct Job
    {
      RunSpec spec;
      RunState state;
      /// what is left of it
      Cost cost;
      /// the fraction of its shear done before this command
      double start = 0.;
    };
  } // namespace

  std::string model_parameter_file(const Campaign &c, const RunSpec &r,
                                   const std::string &summary_text,
                                   const std::string &model)
  {
    const json s = json::parse(summary_text);
    const auto table = rheology::CalibrationTable::read(c.table);
    const double I = s.at("I_zone").get<double>();
    const std::string where = "Parameter 'Systems' in subsection 'Campaign'";
    const std::string dir = c.run_directory(r) + "." + model;
    std::ostringstream o;
    o.precision(10);
    o << "# Continuum model '" << model << "' of the DEM run " << r.name()
      << ", written by `shearzone validate` for the campaign '" << c.name
      << "'\n";
    if (model == "quasi-static")
      {
        // the calibrated mu_eff of each material at the zone's I
        o << "subsection Geometry\n  set Radius = 1\n  set Interface angle = "
          << r.alpha_deg << "\n  set Interface offset = " << r.offset_over_R
          << "\nend\n";
        for (const unsigned int k : {1u, 2u})
          o << "subsection Material " << k << "\n  set Static friction = "
            << table.find(k == 1 ? r.system.mu1 : r.system.mu2, where).evaluate(I)
            << "\nend\n";
        o << "subsection Rheology\n  set Model = quasi-static\nend\n";
      }
    else if (model == "mu(I)" || model == "nonlocal")
      {
        // the run's own scales: R, V, p, d and rho
        const double R = s.at("R_over_Rmin").get<double>() * c.dem.min_radius;
        o << "subsection Calibration\n  set Table = " << c.table << "\nend\n"
          << "subsection Geometry\n  set Radius = " << R
          << "\n  set Interface angle = " << r.alpha_deg
          << "\n  set Interface offset = " << r.offset_over_R * R << "\nend\n"
          << "subsection Loading\n  set Pressure = " << c.dem.pressure
          << "\n  set Wall speed = " << s.at("wall_speed").get<double>()
          << "\nend\n";
        for (const unsigned int k : {1u, 2u})
          {
            o << "subsection Material " << k << "\n  set Calibrated material = mu = "
              << (k == 1 ? r.system.mu1 : r.system.mu2)
              << "\n  set Grain diameter = " << s.at("mean_diameter").get<double>()
              << "\n  set Grain density = " << c.dem.density;
            // the amplitude where the campaign gives one; else the
            // calibrated material's, from the table
            if (const auto A = c.nonlocal_amplitude(k == 1 ? r.system.mu1 :
                                                             r.system.mu2);
                model == "nonlocal" && A)
              o << "\n  set Nonlocal amplitude = " << *A;
            o << "\nend\n";
          }
        o << "subsection Rheology\n  set Model = " << model << "\nend\n";
      }
    else
      throw InputError("Unknown continuum model '" + model + "'.");
    o << "subsection Output\n  set Directory = " << dir
      << "\n  set Write fields = false\n  set Write image = false\n"
      << "  set Sample grid points = " << c.grid_points << "\n  set Verbosity = 0\nend\n";
    return o.str();
  }

  int validate_command(const ValidateOptions &options)
  {
    Campaign c = read_campaign(options.input);
    if (options.jobs > 0)
      c.jobs = options.jobs;
    const std::string runs_dir = c.directory + "/runs";

    // what exists
    std::map<std::string, json> summaries;
    std::vector<Job> todo;
    std::set<std::string> compressions;
    std::vector<double> speeds;
    std::map<std::string, double> compression_ti;
    std::size_t n_finished = 0, n_interrupted = 0;
    for (const RunSpec &r : c.runs)
      {
        json s;
        const RunState st = run_state(c, r, &s);
        if (st == RunState::finished)
          {
            summaries[r.name()] = s;
            ++n_finished;
            if (s.contains("particle_steps_per_second"))
              speeds.push_back(s["particle_steps_per_second"].get<double>());
            compression_ti[r.compression_name()] =
              s.value("compression_time_ti", 200.);
          }
        else
          todo.push_back({r, st, {}});
      }
    std::sort(speeds.begin(), speeds.end());
    // particle-steps per second of one run: the median of this campaign's
    // finished runs, else the engine's measured rate on one core for
    // frictional spheres (results/validation/README.md)
    const double speed = speeds.empty() ? 5e6 : speeds[speeds.size() / 2];
    double total_cost = 0.;
    for (Job &j : todo)
      {
        const std::string cname = j.spec.compression_name();
        const bool compress =
          !fs::is_regular_file(runs_dir + "/" + cname + ".compressed") &&
          compressions.insert(cname).second;
        const double done =
          j.state == RunState::interrupted ?
            progress_of(c.run_directory(j.spec) + ".log") :
            0.;
        j.state == RunState::interrupted ? ++n_interrupted : 0;
        j.start = done;
        const auto ti = compression_ti.find(cname);
        j.cost = dem_cost(c, j.spec, done, compress,
                          ti != compression_ti.end() ? ti->second : 200.);
        total_cost += j.cost.total();
      }
    std::size_t n_models = 0;
    for (const auto &[name, s] : summaries)
      for (const std::string &m : c.models)
        {
          const auto it = std::find_if(c.runs.begin(), c.runs.end(),
                                       [&](const RunSpec &r) { return r.name() == name; });
          if (!solve_is_current(c, *it, m,
                                model_parameter_file(c, *it, s.dump(), m)))
            ++n_models;
        }
    n_models += todo.size() * c.models.size();
    const auto need = needed_calibration(c, summaries);

    std::cout << "validate: campaign '" << c.name << "' in " << c.directory
              << ": " << c.runs.size() << " DEM runs, " << n_finished
              << " finished, " << n_interrupted << " interrupted, "
              << todo.size() - n_interrupted << " to start; " << n_models
              << " continuum solves to do; " << need.size()
              << " calibration points needed" << std::endl;
    if (options.plan)
      {
        for (const RunSpec &r : c.runs)
          {
            const auto it = std::find_if(todo.begin(), todo.end(), [&](const Job &j) {
              return j.spec.name() == r.name();
            });
            std::cout << "  " << std::left << std::setw(36) << r.name() << " "
                      << std::right << std::setw(6) << r.spheres(c.dem)
                      << std::left << " spheres, V = "
                      << std::setprecision(3) << r.wall_speed(c.dem) << " m/s: ";
            if (it == todo.end())
              std::cout << "finished ("
                        << minutes(summaries[r.name()].value("wall_seconds", 0.))
                        << ")";
            else
              std::cout << (it->state == RunState::interrupted ?
                              "interrupted, continues" : "to run")
                        << ", about " << minutes(it->cost.total() / speed)
                        << (it->cost.compression > 0. ?
                              " (with the shared compression " +
                                r.compression_name() + ")" :
                              "");
            std::cout << std::endl;
          }
        for (const auto &n : need)
          std::cout << "  calibration point mu = " << n.mu << ", I = "
                    << n.inertial_number << " (" << n.why << ")"
                    << (c.calibration_campaign.empty() ?
                          ": no Calibration/Campaign to compute it, the "
                          "prediction is extrapolated" :
                          "")
                    << std::endl;
        std::cout << "validate: about " << std::setprecision(3)
                  << total_cost / speed / 3600. << " core-hours of DEM at "
                  << std::setprecision(3) << speed
                  << " particle-steps/s per run (" 
                  << (speeds.empty() ? "the engine's rate on one core"
                                     : "the median of the finished runs")
                  << "), " << minutes(wall_estimate(total_cost, speed, c.jobs, todo.size()))
                  << " with " << c.jobs << " at a time; nothing was run"
                  << std::endl;
        return static_cast<int>(ExitCode::success);
      }

    // the campaign's directory, marked as this campaign's
    fs::create_directories(runs_dir);
    write_file_atomically(c.directory + "/campaign.name", c.name + "\n");
    write_file_atomically(c.directory + "/campaign.prm", c.complete);

    if (options.report_only)
      {
        const json r = write_report(c);
        const bool drawn =
          draw_with_script("validation_report.py", c.directory + "/report");
        std::cout << "validate: report of " << r["runs"].size() << " runs in "
                  << c.directory << "/report/"
                  << (drawn ? "index.html" : "report.json (no page: the "
                                             "script failed)")
                  << ", " << r["verdicts_passed"] << " verdicts passed, "
                  << r["verdicts_failed"] << " failed" << std::endl;
        return static_cast<int>(drawn ? ExitCode::success :
                                        ExitCode::output_failure);
      }

    // computing: this command alone in the directory (two would run the
    // same runs; a report of what exists may be written meanwhile)
    const int lock_fd =
      ::open((c.directory + "/campaign.lock").c_str(), O_RDWR | O_CREAT, 0644);
    if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0)
      throw InputError("Parameter 'Directory' in subsection 'Campaign': another "
                       "`shearzone validate` is working in '" + c.directory +
                       "'. Fix: wait for it to end (or stop it; its runs "
                       "continue from their checkpoints).");
    stop_requested.store(false);
    auto old_int = std::signal(SIGINT, validate_request_stop);
    auto old_term = std::signal(SIGTERM, validate_request_stop);
    struct RestoreSignals
    {
      decltype(old_int) i, t;
      ~RestoreSignals()
      {
        std::signal(SIGINT, i);
        std::signal(SIGTERM, t);
      }
    } restore{old_int, old_term};

    // 1. calibration points for the targets
    if (!need.empty() && !c.calibration_campaign.empty())
      {
        const int rc = run_calibration(c, need);
        if (rc != 0)
          return rc;
      }

    // 2. the DEM runs, Jobs at a time; a run whose compressed state does
    // not exist yet waits while another run that writes it is going
    const std::string self = self_executable();
    std::mutex lock;
    std::set<std::string> compressing;
    std::size_t next_done = 0, n_failed = 0, n_stopped = 0;
    std::size_t solved = 0, n_solve_failed = 0;
    double cost_done = 0.;
    std::vector<bool> taken(todo.size(), false), running(todo.size(), false);
    const auto t0 = std::chrono::steady_clock::now();
    const auto elapsed = [&]() {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    };
    std::cout << "validate: " << todo.size() << " DEM runs, " << c.jobs
              << " at a time, about " << minutes(wall_estimate(total_cost, speed, c.jobs, todo.size()))
              << " (from the cost model at " << std::setprecision(3) << speed
              << " particle-steps/s per run)" << std::endl;
    const auto take = [&]() -> std::optional<std::size_t> {
      for (std::size_t i = 0; i < todo.size(); ++i)
        if (!taken[i])
          {
            const std::string cname = todo[i].spec.compression_name();
            const bool exists =
              fs::is_regular_file(runs_dir + "/" + cname + ".compressed");
            if (!exists && compressing.count(cname))
              continue;
            taken[i] = true;
            if (!exists)
              compressing.insert(cname);
            return i;
          }
      return std::nullopt;
    };
    const auto worker = [&]() {
      while (!stop_requested.load())
        {
          std::optional<std::size_t> k;
          bool left = false;
          {
            std::lock_guard<std::mutex> g(lock);
            k = take();
            if (k)
              running[*k] = true;
            left = std::find(taken.begin(), taken.end(), false) != taken.end();
          }
          if (!k)
            {
              if (!left)
                return;
              // a run waits for the compressed state another one writes
              std::this_thread::sleep_for(std::chrono::milliseconds(200));
              continue;
            }
          const Job &job = todo[*k];
          const std::string dir = c.run_directory(job.spec);
          const bool restart = fs::is_regular_file(dir + ".checkpoint");
          write_file_atomically(dir + ".prm", c.dem_parameter_file(job.spec, restart));
          {
            std::lock_guard<std::mutex> g(lock);
            std::cout << "validate: [" << job.spec.name() << "] "
                      << (restart ? "continues from its checkpoint" : "starts")
                      << " (log: " << dir << ".log)" << std::endl;
          }
          ProcessOptions po;
          po.append_log = true;
          po.stop = &stop_requested;
          const ProcessResult res =
            run_process({self, "dem", dir + ".prm"}, dir + ".log", po);
          if (res.ok() && fs::is_regular_file(dir + "/summary.json"))
            {
              // its continuum solves at once (seconds), so that a report of
              // a campaign stopped later holds them
              json s;
              std::size_t ok = 0, bad = 0;
              try
                {
                  run_state(c, job.spec, &s);
                  solve_models(c, job.spec, s, self, ok, bad);
                }
              catch (const std::exception &e)
                {
                  ++bad;
                  std::cout << "validate: [" << job.spec.name()
                            << "] its continuum solves failed: " << e.what()
                            << std::endl;
                }
              std::lock_guard<std::mutex> g(lock);
              solved += ok;
              n_solve_failed += bad;
            }
          std::lock_guard<std::mutex> g(lock);
          running[*k] = false;
          compressing.erase(job.spec.compression_name());
          if (res.ok() && fs::is_regular_file(dir + "/summary.json"))
            {
              ++next_done;
              cost_done += job.cost.total();
              std::ostringstream o;
              o << "validate: [" << job.spec.name() << "] finished in "
                << minutes(res.wall_seconds) << "; " << next_done << " of "
                << todo.size() << " DEM runs done";
              if (cost_done < total_cost && cost_done > 0.)
                o << ", about "
                  << minutes(elapsed() * (total_cost - cost_done) / cost_done)
                  << " to go";
              std::cout << o.str() << std::endl;
            }
          else if (stop_requested.load() ||
                   res.exit_code == static_cast<int>(ExitCode::interrupted))
            {
              ++n_stopped;
              std::cout << "validate: [" << job.spec.name()
                        << "] interrupted; it continues from its checkpoint "
                           "when the campaign is run again"
                        << std::endl;
            }
          else
            {
              ++n_failed;
              std::cout << "validate: [" << job.spec.name()
                        << "] failed with exit code " << res.exit_code
                        << " (see " << dir << ".log)" << std::endl;
            }
        }
    };
    std::atomic<bool> pool_done{false};
    std::thread monitor([&]() {
      // the campaign's time to go, from the runs' own progress lines
      double last = elapsed();
      while (!pool_done.load())
        {
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
          if (elapsed() - last < 60.)
            continue;
          last = elapsed();
          std::lock_guard<std::mutex> g(lock);
          double going = 0.;
          for (std::size_t i = 0; i < todo.size(); ++i)
            if (running[i])
              {
                const std::string log = c.run_directory(todo[i].spec) + ".log";
                // the shear done by this command: of the whole shear's cost
                const double p = progress_of(log), p0 = todo[i].start;
                if (p0 < 1.)
                  going += todo[i].cost.shear / (1. - p0) * std::max(0., p - p0);
                if (compressed_in(log))
                  going += todo[i].cost.compression;
              }
          const double done = cost_done + going;
          if (done > 0.)
            std::cout << "validate: " << next_done << " of " << todo.size()
                      << " DEM runs done, " << std::fixed << std::setprecision(0)
                      << 100. * done / total_cost << "% of the cost; about "
                      << minutes(elapsed() * (total_cost - done) / done)
                      << " to go" << std::defaultfloat << std::endl;
        }
    });
    {
      std::vector<std::thread> pool;
      for (unsigned int i = 0; i < std::max(1u, c.jobs); ++i)
        pool.emplace_back(worker);
      for (auto &t : pool)
        t.join();
    }
    pool_done.store(true);
    monitor.join();
    if (stop_requested.load() || n_stopped > 0)
      {
        std::cout << "validate: interrupted; run the same command again to "
                     "continue (finished runs are kept, interrupted ones "
                     "continue from their checkpoints)"
                  << std::endl;
        return static_cast<int>(ExitCode::interrupted);
      }

    // 3. calibration points for the zones' inertial numbers
    summaries.clear();
    for (const RunSpec &r : c.runs)
      {
        json s;
        if (run_state(c, r, &s) == RunState::finished)
          summaries[r.name()] = s;
      }
    const auto need_after = needed_calibration(c, summaries);
    if (!need_after.empty() && !c.calibration_campaign.empty())
      {
        const int rc = run_calibration(c, need_after);
        if (rc != 0)
          return rc;
      }

    // 4. the continuum solves of every finished run (again where the
    // calibration or the run changed their parameters)
    for (const RunSpec &r : c.runs)
      {
        const auto it = summaries.find(r.name());
        if (it != summaries.end() &&
            !solve_models(c, r, it->second, self, solved, n_solve_failed))
          return static_cast<int>(ExitCode::interrupted);
      }
    if (solved > 0)
      std::cout << "validate: " << solved << " continuum solves done" << std::endl;

    // 5. the report
    const json report = write_report(c);
    const bool drawn =
      draw_with_script("validation_report.py", c.directory + "/report");
    std::cout << "validate: report of " << report["runs"].size() << " runs in "
              << c.directory << "/report/"
              << (drawn ? "index.html" : "report.json (no page: the script failed)")
              << ", " << report["verdicts_passed"] << " verdicts passed, "
              << report["verdicts_failed"] << " failed" << std::endl;
    if (n_failed > 0 || n_solve_failed > 0)
      return static_cast<int>(ExitCode::numerical_failure);
    return static_cast<int>(drawn ? ExitCode::success : ExitCode::output_failure);
  }
} // namespace shearzone::validation
