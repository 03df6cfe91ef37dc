#include <deal.II/base/parameter_handler.h>

#include <shearzone/calibration/campaign.h>
#include <shearzone/rheology/calibration_table.h>
#include <shearzone/common/files.h>
#include <shearzone/common/parameters.h>
#include <shearzone/common/command.h>
#include <shearzone/common/csv.h>
#include <shearzone/common/log.h>
#include <shearzone/common/revision.h>
#include <shearzone/particles/engine.h>
#include <shearzone/particles/parameters.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

namespace shearzone::calibration
{
  using dealii::ParameterHandler;
  namespace fs = std::filesystem;

  namespace
  {
    const char *campaign_section = "Campaign";
    const char *point_section = "Plane shear";

    std::atomic<bool> stop_requested{false};

    extern "C" void request_stop(int)
    {
      stop_requested.store(true);
    }

    std::vector<double> doubles(const std::string &text,
                                const std::string &entry)
    {
      return parse_number_list(text, campaign_section, entry);
    }

    /// "mu=0.5 I=1e-2 N=8000 kappa=1e3 target=0.01; ..." on the defaults.
    std::vector<PlaneShearParameters>
    additional_points(const std::string &text, const PlaneShearParameters &d)
    {
      std::vector<PlaneShearParameters> out;
      std::stringstream in(text);
      std::string item;
      const std::string where = "Parameter 'Additional points' in subsection '" +
                                std::string(campaign_section) + "'";
      while (std::getline(in, item, ';'))
        {
          std::stringstream words(item);
          std::string word;
          PlaneShearParameters p = d;
          bool mu = false, I = false, any = false;
          while (words >> word)
            {
              any = true;
              const auto eq = word.find('=');
              if (eq == std::string::npos)
                throw InputError(where + ": '" + word + "' is not key=value. "
                                 "Fix: points like 'mu=0.5 I=1e-3; mu=0 "
                                 "I=1e-3 N=8000' (keys mu, I, N, kappa, "
                                 "target, engine).");
              const std::string key = word.substr(0, eq);
              const std::string val = word.substr(eq + 1);
              if (key == "engine")
                {
                  if (val != "native" && val != "lammps")
                    throw InputError(where + ": 'engine=" + val + "' is "
                                     "neither native nor lammps.");
                  p.engine = val;
                  continue;
                }
              char *end = nullptr;
              const double v = std::strtod(val.c_str(), &end);
              if (val.empty() || *end != '\0' || !std::isfinite(v))
                throw InputError(where + ": '" + word + "' has no number "
                                 "after '='.");
              if (key == "mu")
                p.friction = v, mu = true;
              else if (key == "I")
                p.inertial_number = v, I = true;
              else if (key == "N")
                p.particles = static_cast<unsigned int>(v);
              else if (key == "kappa")
                p.stiffness = v;
              else if (key == "target")
                p.target_error = v;
              else
                throw InputError(where + ": unknown key '" + key +
                                 "'. Fix: use mu, I, N, kappa, target or "
                                 "engine.");
            }
          if (!any)
            continue;
          if (!mu || !I)
            throw InputError(where + ": the point '" + item + "' needs both "
                             "mu= and I=.");
          p.check("Campaign/Additional points");
          out.push_back(p);
        }
      return out;
    }

    /// Relative cost of a point: steps ~ (strain / I + t_compression) / dt
    /// with dt ~ kappa^-1/2 and a compression of about 30 t_i.
    double cost(const PlaneShearParameters &p)
    {
      return p.particles * std::sqrt(p.stiffness) *
             ((p.transient_strain + p.minimum_strain) / p.inertial_number + 30.);
    }

    void declare(ParameterHandler &prm)
    {
      using namespace dealii::Patterns;
      prm.enter_subsection(campaign_section);
      prm.declare_entry("Directory", "output/calibration", Anything(),
                        "Output directory. It holds the campaign's state "
                        "(one directory per point with its checkpoint and "
                        "result); run the same command again to continue.");
      prm.declare_entry("Frictions", "0, 0.1, 0.5", Anything(),
                        "Microscopic frictions mu of the sweep (comma-"
                        "separated, each >= 0).");
      prm.declare_entry("Inertial numbers", "1e-2, 3e-2, 1e-1", Anything(),
                        "Inertial numbers I of the sweep (comma-separated, "
                        "each in (0, 1]); every friction is run at every I.");
      prm.declare_entry("Additional points", "", Anything(),
                        "Further points, ';'-separated, each 'mu=M I=I' with "
                        "optional 'N=N kappa=K target=E' overriding the "
                        "defaults of 'Plane shear'. A point whose N or kappa "
                        "differs from the defaults is a finite-size or "
                        "stiffness check: reported in checks.csv against the "
                        "point of the same mu and I, not fitted.");
      prm.declare_entry("Jobs", "1", Integer(1, 64),
                        "Points run at the same time (each on 'Threads' "
                        "threads).");
      prm.declare_entry("Threads", "1", Integer(1, 64),
                        "OpenMP threads of each point.");
      prm.declare_entry("Checkpoint interval", "120", Double(1.),
                        "Wall seconds between checkpoints of a point.");
      prm.declare_entry("Progress interval", "30", Double(0.),
                        "Wall seconds between progress lines of a point.");
      prm.declare_entry("Time limit", "0", Double(0.),
                        "Stop every point with a checkpoint after this many "
                        "wall seconds (0: no limit); the exit code is then 5.");
      prm.declare_entry("Nonlocal amplitudes", "", Anything(),
                        "Fits of the nonlocal model's amplitude A to DEM "
                        "zone widths: a CSV with the columns run, material "
                        "('mu = 0.5'), A and A_err (results/nonlocal-"
                        "calibration/fit.py writes one). The report pools "
                        "each material's fits (weighted mean, its error "
                        "scaled by the fits' scatter) into the table's "
                        "columns nonlocal_A, nonlocal_A_err and "
                        "nonlocal_A_runs, which the continuum's calibrated "
                        "materials read. Empty: no amplitudes.");
      prm.leave_subsection();
      prm.enter_subsection(point_section);
      const PlaneShearParameters d;
      prm.declare_entry("Particles", std::to_string(d.particles), Integer(100),
                        "Number of spheres N, >= 100.");
      prm.declare_entry("Stiffness", "1e4", Double(0.),
                        "kappa = k_n / (p d) (dimensionless, linear spring), "
                        ">= 100.");
      prm.declare_entry("Restitution coefficient", "0.5", Double(0., 1.),
                        "Normal restitution of a binary collision, in (0, 1].");
      prm.declare_entry("Radius ratio", "1.3", Double(1., 3.),
                        "r_max / r_min (radii uniform in [r_min, ratio "
                        "r_min]); d is the mean diameter r_min (1 + ratio).");
      prm.declare_entry("Seed", "1", Integer(0),
                        "Seed of the radii and the random initial positions.");
      prm.declare_entry("Servo rate", "0.1", Double(0.),
                        "Gain g t_i of the servo on L_y: dL_y/dt = g L_y "
                        "(sigma_yy - p) / p, t_i = d sqrt(rho / p); in (0, 1].");
      prm.declare_entry("Transient strain", "1", Double(0.),
                        "Shear strain always discarded at the start of the "
                        "shear (the MSER-5 rule may discard more).");
      prm.declare_entry("Minimum averaging strain", "2", Double(0.),
                        "Least strain averaged over after the transient.");
      prm.declare_entry("Maximum averaging strain", "20", Double(0.),
                        "Most strain averaged over: the run ends there even "
                        "if the target error is not reached (reported).");
      prm.declare_entry("Target error", "0.005", Double(0.),
                        "The run ends when the standard error of mu_eff is at "
                        "most this, the blocking analysis has its plateau "
                        "and the two halves of the window agree within 3 "
                        "standard errors.");
      prm.declare_entry("Sample strain", "0.005", Double(0.),
                        "Shear strain between two stress samples.");
      prm.declare_entry(
        "Engine", "native", Selection("native|lammps"),
        "Engine of the shear: native, or lammps (LAMMPS pair granular, "
        "the same law; the compression stays native, then the shear runs "
        "in LAMMPS: the transient, then segments of 50 samples, each "
        "continuing from the last one's restart file, until the stopping "
        "rule below is met). "
        "LAMMPS points are named ..._lammps.");
      prm.declare_entry("Processes", "1", Integer(1, 1024),
                        "LAMMPS processes (mpirun -np) of a LAMMPS point.");
      prm.declare_entry("LAMMPS command", "lmp", Anything(),
                        "The LAMMPS executable and its options (e.g. 'lmp "
                        "-sf omp') for Engine = lammps.");
      prm.declare_entry("Time step", "0.02", Double(0.),
                        "Time step in units of the contact duration t_c, in "
                        "(0, 0.1].");
      prm.leave_subsection();
    }
  } // namespace

  std::vector<PlaneShearParameters> CampaignParameters::points() const
  {
    std::vector<PlaneShearParameters> out;
    for (const double mu : frictions)
      for (const double I : inertial_numbers)
        {
          PlaneShearParameters p = point;
          p.friction = mu;
          p.inertial_number = I;
          out.push_back(p);
        }
    for (const auto &p : additional)
      {
        const bool seen = std::any_of(out.begin(), out.end(), [&](const auto &q) {
          return q.name() == p.name();
        });
        if (!seen)
          out.push_back(p);
      }
    std::stable_sort(out.begin(), out.end(), [](const auto &a, const auto &b) {
      return cost(a) < cost(b);
    });
    return out;
  }

  bool CampaignParameters::is_check(const PlaneShearParameters &p) const
  {
    return p.particles != point.particles || p.stiffness != point.stiffness ||
           p.engine != point.engine;
  }

  CampaignParameters read_campaign(const std::string &file_or_text,
                                   const bool is_text, std::string *complete,
                                   const std::vector<std::string> &overrides)
  {
    ParameterHandler prm;
    declare(prm);
    parse_parameter_input(file_or_text, prm, is_text, "calibrate", overrides);
    CampaignParameters c;
    prm.enter_subsection(point_section);
    c.point.particles = prm.get_integer("Particles");
    c.point.stiffness = prm.get_double("Stiffness");
    c.point.restitution = prm.get_double("Restitution coefficient");
    c.point.radius_ratio = prm.get_double("Radius ratio");
    c.point.seed = prm.get_integer("Seed");
    c.point.servo_rate = prm.get_double("Servo rate");
    c.point.transient_strain = prm.get_double("Transient strain");
    c.point.minimum_strain = prm.get_double("Minimum averaging strain");
    c.point.maximum_strain = prm.get_double("Maximum averaging strain");
    c.point.target_error = prm.get_double("Target error");
    c.point.sample_strain = prm.get_double("Sample strain");
    c.point.time_step = prm.get_double("Time step");
    c.point.engine = prm.get("Engine");
    c.point.processes = prm.get_integer("Processes");
    c.point.lammps_command = prm.get("LAMMPS command");
    prm.leave_subsection();
    c.point.check(point_section);
    prm.enter_subsection(campaign_section);
    c.directory = output_directory_name(prm.get("Directory"));
    c.frictions = doubles(prm.get("Frictions"), "Frictions");
    c.inertial_numbers = doubles(prm.get("Inertial numbers"), "Inertial numbers");
    c.additional = additional_points(prm.get("Additional points"), c.point);
    c.jobs = prm.get_integer("Jobs");
    c.threads = prm.get_integer("Threads");
    c.checkpoint_seconds = prm.get_double("Checkpoint interval");
    c.progress_seconds = prm.get_double("Progress interval");
    c.time_limit = prm.get_double("Time limit");
    c.nonlocal_amplitudes = prm.get("Nonlocal amplitudes");
    if (!c.nonlocal_amplitudes.empty() && !std::ifstream(c.nonlocal_amplitudes))
      throw InputError("Parameter 'Nonlocal amplitudes' in subsection '" +
                       std::string(campaign_section) + "': '" +
                       c.nonlocal_amplitudes + "' cannot be read. Fix: run "
                       "results/nonlocal-calibration/fit.py, name the "
                       "amplitudes.csv it wrote, or leave the entry empty.");
    prm.leave_subsection();
    for (const double mu : c.frictions)
      require_parameter(mu >= 0., campaign_section, "Frictions", mu,
                                   "be >= 0");
    for (const double I : c.inertial_numbers)
      require_parameter(I > 0. && I <= 1., campaign_section,
                                   "Inertial numbers", I, "lie in (0, 1]");
    if (c.points().empty())
      throw InputError("The campaign has no points. Fix: set 'Frictions' and "
                       "'Inertial numbers', or 'Additional points', in "
                       "subsection 'Campaign'.");
    if (complete)
      {
        std::ostringstream o;
        prm.print_parameters(o, ParameterHandler::PRM);
        *complete = o.str();
      }
    return c;
  }

  namespace
  {
    /// The error bar of a point: the larger of the autocorrelation and
    /// the blocking estimates (calibration/README.md).
    double error_bar(const PlaneShearResult &r)
    {
      return std::max(r.mu_eff_error, r.mu_eff_error_blocking);
    }
  } // namespace

  std::vector<FrictionFits> write_report(const CampaignParameters &prm)
  {
    const std::string dir = prm.directory;
    fs::create_directories(dir);
    struct Row
    {
      PlaneShearParameters p;
      PlaneShearResult r;
      std::string revision;
    };
    std::vector<Row> done;
    std::size_t pending = 0, failed = 0;
    for (const auto &p : prm.points())
      {
        const std::string pdir = dir + "/points/" + p.name();
        PlaneShearResult r;
        if (read_result(p, pdir, r))
          {
            std::string revision;
            std::ifstream in(pdir + "/result.json");
            nlohmann::json j;
            in >> j;
            revision = j.value("revision", "");
            done.push_back({p, r, revision});
          }
        else if (fs::exists(pdir + "/failed.txt"))
          ++failed;
        else
          ++pending;
      }
    const auto row_cells = [](const Row &w) {
      return std::vector<CsvCell>{
        w.p.friction,
        w.r.inertial_number,
        w.r.mu_eff,
        error_bar(w.r),
        w.r.volume_fraction,
        w.r.coordination,
        static_cast<long long>(w.p.particles),
        w.p.stiffness,
        w.p.inertial_number,
        w.r.volume_fraction_error,
        w.r.coordination_error,
        w.r.normal_stress,
        w.r.transient_strain,
        w.r.averaged_strain,
        w.r.drift_z,
        static_cast<long long>(w.r.reached_target ? 1 : 0),
        w.r.mu_eff_error,
        w.r.mu_eff_error_blocking,
        w.r.correlation_strain,
        w.r.wall_seconds,
        w.revision};
    };
    const std::vector<std::string> header = {
      "mu", "I", "mu_eff", "mu_eff_err", "phi", "Z", "N", "kappa",
      "I_imposed", "phi_err", "Z_err", "sigma_yy_over_p", "transient_strain",
      "averaged_strain", "drift_z", "reached_target",
      "mu_eff_err_autocorrelation", "mu_eff_err_blocking",
      "correlation_strain", "wall_seconds", "revision"};
    std::vector<std::string> check_header = header;
    check_header.insert(check_header.end(),
                        {"mu_eff_reference", "difference_in_errors"});
    CsvWriter points(header), checks(check_header);
    std::vector<FrictionFits> fits;
    for (const auto &w : done)
      if (!prm.is_check(w.p))
        {
          points.add_row(row_cells(w));
          auto f = std::find_if(fits.begin(), fits.end(), [&](const auto &x) {
            return x.friction == w.p.friction;
          });
          if (f == fits.end())
            {
              fits.push_back({});
              fits.back().friction = w.p.friction;
              f = fits.end() - 1;
            }
          f->points.push_back({w.r.inertial_number, w.r.mu_eff,
                               error_bar(w.r)});
        }
    for (const auto &w : done)
      if (prm.is_check(w.p))
        {
          std::vector<CsvCell> row = row_cells(w);
          const auto ref = std::find_if(done.begin(), done.end(), [&](const Row &x) {
            return !prm.is_check(x.p) && x.p.friction == w.p.friction &&
                   x.p.inertial_number == w.p.inertial_number;
          });
          // the reference point of the same mu and I, where it exists
          if (ref != done.end())
            {
              row.push_back(ref->r.mu_eff);
              row.push_back((w.r.mu_eff - ref->r.mu_eff) /
                            std::hypot(error_bar(w.r), error_bar(ref->r)));
            }
          else
            row.insert(row.end(), {std::string(), std::string()});
          checks.add_row(row);
        }
    std::sort(fits.begin(), fits.end(),
              [](const auto &a, const auto &b) { return a.friction < b.friction; });
    CsvWriter fit_csv({"mu", "form", "c0", "c0_err", "c1", "c1_err", "theta",
                       "theta_err", "chi2", "dof", "theta_at_bound",
                       "residuals"});
    rheology::CalibrationTable table;
    for (auto &f : fits)
      {
        std::sort(f.points.begin(), f.points.end(),
                  [](const auto &a, const auto &b) { return a.I < b.I; });
        if (f.points.size() < 3)
          continue;
        f.fitted = true;
        f.mu_i = fit_law(f.points, LawForm::mu_i);
        f.power = fit_law(f.points, LawForm::power_law);
        for (const LawFit *l : {&f.mu_i, &f.power})
          {
            std::vector<CsvCell> row = {f.friction, l->name()};
            for (unsigned int k = 0; k < 3; ++k)
              row.insert(row.end(), {l->parameters[k], l->error(k)});
            // the normalised residuals of the points, by increasing I
            std::ostringstream residuals;
            for (std::size_t k = 0; k < l->residuals.size(); ++k)
              residuals << (k ? ";" : "") << std::setprecision(3)
                        << l->residuals[k];
            row.insert(row.end(),
                       {l->chi2, static_cast<long long>(l->dof),
                        static_cast<long long>(l->theta_at_bound ? 1 : 0),
                        residuals.str()});
            fit_csv.add_row(row);
          }
        // the adopted form: the mu(I) law, unless the power law fits
        // better by more than Delta chi^2 = 1 (possible only with a degree
        // of freedom), or unless the mu(I) law's I_0 is unconstrained (at
        // its bound: mu_s has no error bar); its c_0 is the quasi-static
        // mu_eff
        const bool power_better =
          (f.mu_i.dof > 0 && f.power.chi2 < f.mu_i.chi2 - 1.) ||
          (f.mu_i.theta_at_bound && !f.power.theta_at_bound);
        rheology::CalibratedMaterial m;
        m.mu = f.friction;
        m.form = power_better ? LawForm::power_law : LawForm::mu_i;
        m.mu_i = f.mu_i.mu_i();
        m.mu_s_error = f.mu_i.error(0);
        m.mu_2_error = f.mu_i.mu_2_error();
        m.I_0_error = f.mu_i.theta_at_bound ? HUGE_VAL : f.mu_i.error(2);
        m.chi2_mu_i = f.mu_i.chi2;
        m.power.mu_0 = f.power.parameters[0];
        m.power.a = f.power.parameters[1];
        m.power.b = f.power.parameters[2];
        m.mu_0_error = f.power.error(0);
        m.a_error = f.power.error(1);
        m.b_error = f.power.error(2);
        m.chi2_power = f.power.chi2;
        m.mu_i_covariance = f.mu_i.covariance;
        m.power_covariance = f.power.covariance;
        m.points = static_cast<int>(f.points.size());
        m.I_min = f.points.front().I;
        m.I_max = f.points.back().I;
        table.materials.push_back(m);
      }
    if (!prm.nonlocal_amplitudes.empty())
      table.add_nonlocal_amplitudes(prm.nonlocal_amplitudes);
    points.write(dir + "/points.csv");
    checks.write(dir + "/checks.csv");
    fit_csv.write(dir + "/fits.csv");
    table.write(dir + "/mu_eff.csv");
    std::cout << "calibrate: report in " << dir << ": " << done.size()
              << " points finished, " << pending << " pending, " << failed
              << " failed" << std::endl;
    for (const auto &f : fits)
      if (f.fitted)
        std::cout << "calibrate:   mu = " << f.friction << ": mu_s = "
                  << std::setprecision(4) << f.mu_i.parameters[0] << " +- "
                  << std::setprecision(2) << f.mu_i.error(0) << ", mu_0 = "
                  << std::setprecision(4) << f.power.parameters[0] << " +- "
                  << std::setprecision(2) << f.power.error(0)
                  << " (mu(I): chi2 " << f.mu_i.chi2 << ", power law: chi2 "
                  << f.power.chi2 << ")" << std::endl;
    for (const rheology::CalibratedMaterial &m : table.materials)
      if (m.has_nonlocal_amplitude())
        std::cout << "calibrate:   mu = " << m.mu << ": nonlocal A = "
                  << std::setprecision(4) << m.nonlocal_amplitude << " +- "
                  << std::setprecision(2) << m.nonlocal_amplitude_error
                  << " (" << m.nonlocal_amplitude_runs << ")" << std::endl;
    if (!done.empty())
      draw_with_script("plot_calibration.py", dir);
    return fits;
  }

  int run_campaign(const CampaignParameters &prm)
  {
    const std::vector<PlaneShearParameters> all = prm.points();
    std::vector<PlaneShearParameters> todo;
    for (const auto &p : all)
      {
        PlaneShearResult r;
        if (!read_result(p, prm.directory + "/points/" + p.name(), r))
          todo.push_back(p);
      }
    double total = 0.;
    for (const auto &p : todo)
      total += cost(p);
    std::cout << "calibrate: " << all.size() << " points, "
              << all.size() - todo.size() << " finished before, "
              << todo.size() << " to run, " << prm.jobs << " at a time"
              << std::endl;
    stop_requested.store(false);
    auto old_int = std::signal(SIGINT, request_stop);
    auto old_term = std::signal(SIGTERM, request_stop);
    std::mutex lock;
    std::size_t next = 0, n_failed = 0, n_interrupted = 0, n_done = 0;
    double cost_done = 0.;
    const auto t0 = std::chrono::steady_clock::now();
    const auto elapsed = [&]() {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    };
    const auto say = [&](const std::string &line) {
      std::lock_guard<std::mutex> g(lock);
      std::cout << "calibrate: " << line << std::endl;
    };
    const auto worker = [&]() {
      while (true)
        {
          PlaneShearParameters p;
          {
            std::lock_guard<std::mutex> g(lock);
            if (next >= todo.size() || stop_requested.load())
              return;
            p = todo[next++];
          }
          const std::string pdir = prm.directory + "/points/" + p.name();
          PointControl control;
          control.stop = &stop_requested;
          control.checkpoint_seconds = prm.checkpoint_seconds;
          control.progress_seconds = prm.progress_seconds;
          control.threads = prm.threads;
          control.log = say;
          PlaneShearResult r;
          try
            {
              fs::remove(pdir + "/failed.txt");
              const PointStatus s = run_point(p, pdir, control, r);
              std::lock_guard<std::mutex> g(lock);
              if (s == PointStatus::interrupted)
                ++n_interrupted;
              else
                {
                  ++n_done;
                  cost_done += cost(p);
                  const double t = elapsed();
                  std::ostringstream o;
                  o << "calibrate: " << n_done << " of " << todo.size()
                    << " points done";
                  if (cost_done < total)
                    o << ", ETA " << std::fixed << std::setprecision(1)
                      << t * (total - cost_done) / cost_done / 60.
                      << " min (from the cost model N kappa^1/2 (strain / I + 30))";
                  std::cout << o.str() << std::endl;
                }
            }
          catch (const std::exception &e)
            {
              std::lock_guard<std::mutex> g(lock);
              ++n_failed;
              std::cout << "calibrate: [" << p.name() << "] failed: "
                        << e.what() << std::endl;
              try
                {
                  fs::create_directories(pdir);
                  write_file_atomically(pdir + "/failed.txt",
                                                   std::string(e.what()) + "\n");
                }
              catch (const std::exception &)
                {}
            }
        }
    };
    std::atomic<bool> finished{false};
    std::thread monitor([&]() {
      while (!finished.load())
        {
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
          if (prm.time_limit > 0. && elapsed() > prm.time_limit &&
              !stop_requested.load())
            {
              say("time limit of " + std::to_string(prm.time_limit) +
                  " s reached: stopping with checkpoints");
              stop_requested.store(true);
            }
        }
    });
    std::vector<std::thread> workers;
    for (unsigned int k = 0; k < std::max(1u, prm.jobs); ++k)
      workers.emplace_back(worker);
    for (auto &w : workers)
      w.join();
    finished.store(true);
    monitor.join();
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    const bool interrupted = n_interrupted > 0 || next < todo.size();
    write_report(prm);
    if (n_failed > 0)
      {
        std::cout << "calibrate: " << n_failed << " point(s) failed (see "
                  << "failed.txt in their directories)" << std::endl;
        return numerical_failure;
      }
    if (interrupted)
      {
        std::cout << "calibrate: interrupted; run the same command again to "
                     "continue from the checkpoints" << std::endl;
        return interrupted;
      }
    return success;
  }

  std::string parameter_documentation()
  {
    return parameter_listing(&declare);
  }

  int evaluate_command(const std::string &table_file, const double mu,
                       const std::vector<double> &inertial_numbers)
  {
    return report_errors("calibrate --evaluate", MPI_COMM_SELF, [&]() {
      for (const double I : inertial_numbers)
        if (!(I >= 0.) || !std::isfinite(I))
          throw InputError("--inertial-number " + CsvWriter::format(I) +
                           " is not allowed: it must be a finite number >= 0 "
                           "(0: the quasi-static limit).");
      const rheology::CalibrationTable table =
        rheology::CalibrationTable::read(table_file);
      const rheology::CalibratedMaterial &m =
        table.find(mu, "--mu " + CsvWriter::format(mu));
      // what was asked, on stderr: stdout is the CSV table alone
      std::cerr << table_file << ", mu = " << CsvWriter::format(m.mu)
                << ": adopted form " << rheology::form_name(m.form) << ", "
                << m.points << " points at I = " << CsvWriter::format(m.I_min)
                << " .. " << CsvWriter::format(m.I_max) << std::endl;
      CsvWriter csv({"mu", "inertial_number", "mu_eff", "standard_error",
                     "form", "extrapolated"});
      for (const double I : inertial_numbers)
        csv.add_row({m.mu, I, m.evaluate(I), m.standard_error(I),
                     std::string(rheology::form_name(m.form)),
                     static_cast<long long>(I > 0. && (I < m.I_min ||
                                                       I > m.I_max))});
      std::cout << csv.text() << std::flush;
      return static_cast<int>(success);
    });
  }

  int calibrate_command(const CalibrateOptions &options)
  {
    return report_errors("calibrate", MPI_COMM_SELF, [&]() -> int {
      std::string complete;
      CampaignParameters prm =
        read_campaign(options.input.file, false, &complete,
                      options.input.overrides);
      if (options.time_limit >= 0.)
        prm.time_limit = options.time_limit;
      fs::create_directories(prm.directory);
      // the campaign's directory is not staged (its points are resumed in
      // place): its log grows by one part per command
      LogFile log(prm.directory + "/log.txt", true);
      if (options.report_only)
        {
          write_report(prm);
          return success;
        }
      write_file_atomically(prm.directory + "/parameters.prm", complete);
      return run_campaign(prm);
    });
  }
} // namespace shearzone::calibration
