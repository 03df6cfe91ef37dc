#include <shearzone/calibration/plane_shear.h>
#include <shearzone/calibration/statistics.h>
#include <shearzone/common/csv.h>
#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/common/hash.h>
#include <shearzone/common/parameters.h>
#include <shearzone/common/command.h>
#include <shearzone/common/revision.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/lammps.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/run_loop.h>
#include <shearzone/particles/scene.h>

#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace shearzone::calibration
{
  namespace fs = std::filesystem;

  namespace
  {
    // the units of the scene: mean diameter, grain density, pressure
    constexpr double diameter = 1e-3, density = 2500., pressure = 100.;
    // inertial time t_i = d sqrt(rho / p)
    const double inertial_time = diameter * std::sqrt(density / pressure);

    std::string number(const double v)
    {
      std::ostringstream o;
      o << std::setprecision(6) << v;
      return o.str();
    }

    std::string hex(const std::uint64_t h)
    {
      std::ostringstream o;
      o << std::hex << std::setw(16) << std::setfill('0') << h;
      return o.str();
    }

    /// Shear rate of the point (1/s).
    double shear_rate(const PlaneShearParameters &s)
    {
      return s.inertial_number / inertial_time;
    }

    /// The DEM parameters of the point's box (shear off: the compression).
    particles::DemParameters dem_parameters(const PlaneShearParameters &s)
    {
      particles::DemParameters d;
      d.particles.number = s.particles;
      d.particles.radius_ratio = s.radius_ratio;
      // uniform radii in [r_min, ratio r_min]: mean diameter r_min (1 + ratio)
      d.particles.min_radius = diameter / (1. + s.radius_ratio);
      d.particles.density = density;
      d.particles.seed = s.seed;
      d.contact.law.normal_law = particles::NormalLaw::linear;
      d.contact.law.normal_stiffness = s.stiffness * pressure * diameter;
      d.contact.law.damping = particles::DampingMode::restitution;
      d.contact.law.restitution = s.restitution;
      d.contact.law.friction = {s.friction};
      d.box.initial_volume_fraction = 0.3;
      // L_y shrinks by about two in the compression: roughly cubic after it
      d.box.aspect = {1., 2., 1.};
      d.box.shear_rate = 0.;
      d.pressure.pressure = pressure;
      d.pressure.servo_rate = s.servo_rate / inertial_time;
      d.run.time_step = 0.;
      d.run.skin = 0.2;
      return d;
    }

    /// The engine of the point with its time step, set up.
    particles::Engine make_point_engine(const PlaneShearParameters &s)
    {
      particles::DemParameters d = dem_parameters(s);
      const particles::Engine probe = particles::make_engine(d);
      // largest_stable_time_step() is t_c / 10
      d.run.time_step = 10. * s.time_step * probe.largest_stable_time_step();
      return particles::make_set_up_engine(d);
    }

    ShearSample take_sample(const particles::Engine &e)
    {
      const particles::Measurement m = e.measure();
      ShearSample q;
      q.strain = e.strain();
      q.shear_stress = -(m.stress_contact[1] + m.stress_kinetic[1]) / pressure;
      q.normal_stress = (m.stress_contact[4] + m.stress_kinetic[4]) / pressure;
      q.volume_fraction = m.volume_fraction;
      q.coordination = m.coordination;
      return q;
    }

    /**
     * The compression of a point: to the target stress nearly at rest,
     * sigma_yy within 1 % of p and the kinetic energy per sphere below
     * 1e-6 p d^3 (velocity fluctuations of an inertial number of about
     * 1e-3), checked every 100 steps, after at least one servo time; at
     * most 2000 t_i. No checkpoint but when stopped.
     */
    particles::PhaseEnd compress(const PlaneShearParameters &prm,
                                 particles::Engine &engine,
                                 particles::RunLoop &loop,
                                 const std::function<bool()> &stopping)
    {
      const double n = static_cast<double>(engine.particles().size());
      const double ke_scale = 1e-6 * pressure * std::pow(diameter, 3) * n;
      const double servo_time = inertial_time / prm.servo_rate;
      particles::RunPhase phase;
      phase.checkpoints = false;
      phase.steps = [](std::uint64_t) { return std::uint64_t{100}; };
      phase.after = [&]() {
        const particles::Measurement m = engine.measure();
        const double syy =
          (m.stress_contact[4] + m.stress_kinetic[4]) / pressure;
        if (engine.time() > servo_time && std::fabs(syy - 1.) < 0.01 &&
            m.kinetic_energy < ke_scale)
          return particles::StepOutcome::done;
        if (engine.time() > 2000. * inertial_time)
          throw particles::NumericalBlowUp(
            "Point " + prm.name() + ": the compression did not settle at "
            "p within 2000 t_i (sigma_yy/p = " + number(syy) +
            ", volume fraction " + number(m.volume_fraction) +
            "). Fix: a larger 'Servo rate' or a larger 'Restitution "
            "coefficient' damping.");
        return stopping() ? particles::StepOutcome::stop :
                            particles::StepOutcome::go_on;
      };
      return loop.run(phase);
    }

    /// The shear starts: Lees-Edwards images at @p gdot and the streaming
    /// profile added to the free spheres' velocities.
    void start_shear(particles::Engine &engine, const double gdot)
    {
      engine.set_shear_rate(gdot);
      auto &p = engine.particles();
      const double ly = engine.box().length.y;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.group[i] == 0)
          p.v[i].x += gdot * (p.x[i].y - 0.5 * ly);
    }

    nlohmann::json parameters_json(const PlaneShearParameters &s)
    {
      nlohmann::json j;
      j["friction"] = s.friction;
      j["inertial_number"] = s.inertial_number;
      j["particles"] = s.particles;
      j["stiffness"] = s.stiffness;
      j["restitution"] = s.restitution;
      j["radius_ratio"] = s.radius_ratio;
      j["seed"] = s.seed;
      j["servo_rate"] = s.servo_rate;
      j["transient_strain"] = s.transient_strain;
      j["minimum_strain"] = s.minimum_strain;
      j["maximum_strain"] = s.maximum_strain;
      j["target_error"] = s.target_error;
      j["sample_strain"] = s.sample_strain;
      j["time_step"] = s.time_step;
      j["engine"] = s.engine;
      if (s.engine == "lammps")
        j["processes"] = s.processes;
      return j;
    }

    nlohmann::json result_json(const PlaneShearResult &r)
    {
      nlohmann::json j;
      j["mu_eff"] = r.mu_eff;
      j["mu_eff_error"] = r.mu_eff_error;
      j["error_converged"] = r.error_converged;
      j["volume_fraction"] = r.volume_fraction;
      j["volume_fraction_error"] = r.volume_fraction_error;
      j["coordination"] = r.coordination;
      j["coordination_error"] = r.coordination_error;
      j["normal_stress_over_p"] = r.normal_stress;
      j["inertial_number"] = r.inertial_number;
      j["transient_strain"] = r.transient_strain;
      j["averaged_strain"] = r.averaged_strain;
      j["drift_z"] = r.drift_z;
      j["mu_eff_error_blocking"] = r.mu_eff_error_blocking;
      j["correlation_strain"] = r.correlation_strain;
      j["samples"] = r.samples;
      j["reached_target"] = r.reached_target;
      j["compression_time_ti"] = r.compression_time;
      j["steps"] = r.steps;
      j["wall_seconds"] = r.wall_seconds;
      j["particle_steps_per_second"] = r.particle_steps_per_second;
      return j;
    }

    /// A finished LAMMPS segment @p k of @p ldir: its log ends with the
    /// deck's last line and its restart file was renamed into place.
    bool segment_finished(const std::string &ldir, const unsigned int k)
    {
      const std::string log = ldir + "/log_" + std::to_string(k) + ".lammps";
      if (!fs::exists(ldir + "/restart_" + std::to_string(k) + ".lammps") ||
          !fs::exists(log))
        return false;
      std::ifstream in(log);
      std::string line;
      bool done = false;
      while (std::getline(in, line))
        done = done || line.rfind("shearzone: finished", 0) == 0;
      return done;
    }

    /**
     * The shear of a compressed point in LAMMPS (Engine = lammps), from
     * the native @p engine's state at the start of the shear (streaming
     * profile added): the transient, then segments of 50 samples, segment
     * k continuing from segment k - 1's restart file,
     * each sample taken as the native one (-sigma_xy / p, sigma_yy / p,
     * volume fraction, contacts per sphere), until the native stopping
     * rule holds. Finished segments are kept: an interrupted point
     * continues after its last finished segment. Returns false if
     * stopped (by @p stopping, or before a segment that would start at or
     * beyond @p stop_at_strain).
     */
    bool shear_in_lammps(const PlaneShearParameters &prm,
                         const particles::Engine &engine,
                         const std::string &dir,
                         const std::function<bool()> &stopping,
                         const double stop_at_strain,
                         const std::function<void(const std::string &)> &log,
                         std::vector<ShearSample> &samples,
                         PlaneShearResult &result, double &lammps_seconds,
                         std::uint64_t &lammps_steps)
    {
      const std::string tag = "[" + prm.name() + "] ";
      const std::string ldir = dir + "/lammps";
      fs::create_directories(ldir);
      const double gdot = shear_rate(prm);
      const double dt = engine.parameters().time_step;
      const unsigned int n_types = 1;
      const std::uint64_t per_sample = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(
             std::llround(prm.sample_strain / (gdot * dt))));
      const double strain_end = prm.transient_strain + prm.maximum_strain;
      const double strain_min = prm.transient_strain + prm.minimum_strain;
      // LAMMPS's streaming profile (temp/deform, remap v) is 0 at y = 0;
      // the native one is centred: the same flow, shifted by gdot L_y / 2
      const double shift = 0.5 * gdot * engine.box().length.y;
      write_file_atomically(ldir + "/system.data",
                            particles::periodic_data_file(engine, n_types,
                                                          true, shift));
      samples.clear();
      lammps_seconds = 0.;
      lammps_steps = 0;
      unsigned int k = 0;
      for (;; ++k)
        {
          const std::string series =
            ldir + "/series_" + std::to_string(k) + ".txt";
          const bool finished = segment_finished(ldir, k);
          if (!finished)
            {
              const double strain0 = samples.empty() ? 0. : samples.back().strain;
              if (stopping() || strain0 >= stop_at_strain)
                return false;
              particles::PlaneShearDeck deck;
              deck.shear_rate = gdot;
              deck.pressure = pressure;
              deck.servo_rate = prm.servo_rate / inertial_time;
              deck.frame_velocity = shift;
              deck.sample_interval = per_sample;
              // the first segment is the transient, in which L_y changes
              // by the shear's dilatancy (about 2 %); fix deform tilts the
              // box at gdot times L_y at the segment's start, so that the
              // later, shorter segments keep the shear rate within the
              // servo's fluctuations of L_y
              const std::uint64_t n_samples =
                k == 0 ? std::max<std::uint64_t>(
                           1, static_cast<std::uint64_t>(std::ceil(
                                prm.transient_strain / prm.sample_strain -
                                1e-9))) :
                         50;
              deck.steps = n_samples * per_sample;
              deck.strain_before = strain0;
              deck.continues = k > 0;
              deck.input = "in_" + std::to_string(k) + ".lammps";
              deck.series = "series_" + std::to_string(k) + ".txt";
              deck.restart_in =
                k > 0 ? "restart_" + std::to_string(k - 1) + ".lammps" : "";
              deck.restart_out = "restart_" + std::to_string(k) + ".lammps";
              const std::string script =
                particles::plane_shear_script(engine, deck);
              write_file_atomically(ldir + "/" + deck.input, script);
              const std::string lg = "log_" + std::to_string(k) + ".lammps";
              log(tag + "LAMMPS segment " + std::to_string(k) + " on " +
                  std::to_string(prm.processes) + " process(es), strain " +
                  number(strain0) + " to " +
                  number(strain0 + n_samples * prm.sample_strain));
              const std::string screen =
                ldir + "/screen_" + std::to_string(k) + ".txt";
              const particles::LammpsRun run = particles::run_lammps(
                prm.lammps_command, prm.processes, ldir, deck.input, lg, screen);
              if (!run.result.ok())
                {
                  // a segment stopped by a signal is interrupted, not failed
                  if (stopping())
                    return false;
                  particles::explain_lammps_failure(
                    run, ldir, lg, screen, "Point " + prm.name() + ": LAMMPS",
                    "'LAMMPS command' in subsection 'Plane shear' naming an "
                    "executable on the PATH.");
                }
              particles::check_lammps_log(ldir + "/" + lg,
                                          "shearzone: finished");
            }
          const particles::LammpsLoopTimes t = particles::lammps_loop_times(
            ldir + "/log_" + std::to_string(k) + ".lammps");
          lammps_seconds += t.seconds;
          lammps_steps += t.steps;
          // each segment also prints the row of its first step, the last
          // one of the segment before (or strain 0): not a new sample
          const double strain_before =
            samples.empty() ? 0. : samples.back().strain;
          for (const auto &row : particles::read_plane_shear_series(series))
            {
              if (row.strain <= strain_before + 0.5 * prm.sample_strain)
                continue;
              ShearSample q;
              q.strain = row.strain;
              q.shear_stress = -row.stress[3] / pressure;
              q.normal_stress = row.stress[1] / pressure;
              q.volume_fraction = row.volume_fraction;
              q.coordination = row.coordination;
              samples.push_back(q);
            }
          if (samples.empty())
            throw NumericalFailure(
              "Point " + prm.name() + ": the LAMMPS segment " +
              std::to_string(k) + " wrote no samples (" + series + ").");
          const double strain = samples.back().strain;
          if (strain + 1e-9 >= strain_min)
            {
              result = analyse(prm, samples);
              if (result.reached_target || strain + 1e-9 >= strain_end)
                return true;
            }
          if (finished)
            log(tag + "LAMMPS segment " + std::to_string(k) +
                " finished before, strain " + number(strain));
        }
    }
  } // namespace

  std::string PlaneShearParameters::name() const
  {
    return "mu" + number(friction) + "_I" + number(inertial_number) + "_N" +
           std::to_string(particles) + "_kappa" + number(stiffness) +
           (engine == "lammps" ? "_lammps" : "");
  }

  std::uint64_t PlaneShearParameters::physics_hash() const
  {
    std::ostringstream s;
    s.precision(17);
    s << friction << ' ' << inertial_number << ' ' << particles << ' '
      << stiffness << ' ' << restitution << ' ' << radius_ratio << ' ' << seed
      << ' ' << servo_rate << ' ' << sample_strain << ' ' << time_step;
    // the native engine keeps the hashes of the points measured before
    // the engine could be chosen
    if (engine != "native")
      s << ' ' << engine;
    return fnv1a(s.str());
  }

  std::uint64_t PlaneShearParameters::result_hash() const
  {
    std::ostringstream s;
    s.precision(17);
    s << physics_hash() << ' ' << transient_strain << ' ' << minimum_strain
      << ' ' << maximum_strain << ' ' << target_error;
    return fnv1a(s.str());
  }

  void PlaneShearParameters::check(const std::string &section) const
  {
    require_parameter(friction >= 0., section, "Friction", friction, "be >= 0");
    require_parameter(inertial_number > 0. && inertial_number <= 1., section,
                      "Inertial number", inertial_number, "lie in (0, 1]");
    require_parameter(particles >= 100, section, "Particles", particles,
                      "be >= 100 (the box edge must exceed twice the cut-off)");
    require_parameter(stiffness >= 1e2, section, "Stiffness", stiffness,
                      "be >= 100 (softer grains overlap by more than 1 %)");
    require_parameter(restitution > 0. && restitution <= 1., section,
                      "Restitution coefficient", restitution, "lie in (0, 1]");
    require_parameter(radius_ratio >= 1. && radius_ratio <= 3., section,
                      "Radius ratio", radius_ratio, "lie in [1, 3]");
    require_parameter(servo_rate > 0. && servo_rate <= 1., section,
                      "Servo rate", servo_rate,
                      "lie in (0, 1] (units of 1/t_i; larger gains make the "
                      "box edge ring)");
    require_parameter(transient_strain >= 0., section, "Transient strain",
                      transient_strain, "be >= 0");
    require_parameter(minimum_strain > 0., section, "Minimum averaging strain",
                      minimum_strain, "be > 0");
    require_parameter(maximum_strain >= minimum_strain, section,
                      "Maximum averaging strain", maximum_strain,
                      "be >= the minimum averaging strain");
    require_parameter(target_error > 0., section, "Target error",
                      target_error, "be > 0");
    require_parameter(sample_strain > 0. && 64. * sample_strain <= minimum_strain,
                      section, "Sample strain", sample_strain,
                      "be > 0 and give at least 64 samples over the minimum "
                      "averaging strain (MSER-5 may drop half of them; the "
                      "analysis needs 32)");
    require_parameter(time_step > 0. && time_step <= 0.1, section, "Time step",
                      time_step,
                      "lie in (0, 0.1] (units of the contact duration; 0.1 is "
                      "the stability limit)");
  }

  PlaneShearResult analyse(const PlaneShearParameters &prm,
                           const std::vector<ShearSample> &samples)
  {
    std::size_t first = 0;
    while (first < samples.size() &&
           samples[first].strain < prm.transient_strain)
      ++first;
    std::vector<double> ratio;
    for (std::size_t k = first; k < samples.size(); ++k)
      ratio.push_back(samples[k].shear_stress / samples[k].normal_stress);
    const std::size_t cut = mser_truncation(ratio);
    first += cut;
    ratio.erase(ratio.begin(), ratio.begin() + cut);
    if (ratio.size() < 32)
      throw std::invalid_argument(
        "the steady part holds " + std::to_string(ratio.size()) +
        " samples; the analysis needs 32");
    PlaneShearResult r;
    double tau = 0., sigma = 0.;
    std::vector<double> phi, z;
    for (std::size_t k = first; k < samples.size(); ++k)
      {
        tau += samples[k].shear_stress;
        sigma += samples[k].normal_stress;
        phi.push_back(samples[k].volume_fraction);
        z.push_back(samples[k].coordination);
      }
    const double n = static_cast<double>(samples.size() - first);
    tau /= n;
    sigma /= n;
    r.mu_eff = tau / sigma;
    // the error of a ratio of means: blocking of the linearised ratio
    std::vector<double> lin;
    for (std::size_t k = first; k < samples.size(); ++k)
      lin.push_back((samples[k].shear_stress -
                     r.mu_eff * samples[k].normal_stress) / sigma);
    const AutocorrelationAverage a = autocorrelation_average(lin);
    r.mu_eff_error = a.error;
    r.error_converged = a.converged;
    r.correlation_strain = a.tau * prm.sample_strain;
    r.mu_eff_error_blocking = block_average(lin).error;
    const AutocorrelationAverage bp = autocorrelation_average(phi),
                                 bz = autocorrelation_average(z);
    r.volume_fraction = bp.mean;
    r.volume_fraction_error = bp.error;
    r.coordination = bz.mean;
    r.coordination_error = bz.error;
    r.normal_stress = sigma;
    r.inertial_number = prm.inertial_number / std::sqrt(sigma);
    r.transient_strain = first > 0 ? samples[first - 1].strain : 0.;
    r.averaged_strain = samples.back().strain - r.transient_strain;
    r.drift_z = ratio.size() >= 32 ? drift(ratio).z : 0.;
    r.samples = samples.size() - first;
    r.reached_target = r.error_converged && r.mu_eff_error <= prm.target_error &&
                       r.drift_z < 3. &&
                       r.averaged_strain >= prm.minimum_strain;
    return r;
  }

  void write_result(const PlaneShearParameters &prm, const std::string &dir,
                    const PlaneShearResult &result)
  {
    nlohmann::json j;
    j["revision"] = revision();
    j["name"] = prm.name();
    j["result_hash"] = hex(prm.result_hash());
    j["parameters"] = parameters_json(prm);
    j["result"] = result_json(result);
    write_file_atomically(dir + "/result.json", j.dump(2) + "\n");
  }

  bool read_result(const PlaneShearParameters &prm, const std::string &dir,
                   PlaneShearResult &r)
  {
    std::ifstream in(dir + "/result.json");
    if (!in)
      return false;
    nlohmann::json j;
    try
      {
        in >> j;
        if (j.at("result_hash").get<std::string>() != hex(prm.result_hash()))
          return false;
        const auto &q = j.at("result");
        r.mu_eff = q.at("mu_eff");
        r.mu_eff_error = q.at("mu_eff_error");
        r.error_converged = q.at("error_converged");
        r.volume_fraction = q.at("volume_fraction");
        r.volume_fraction_error = q.at("volume_fraction_error");
        r.coordination = q.at("coordination");
        r.coordination_error = q.at("coordination_error");
        r.normal_stress = q.at("normal_stress_over_p");
        r.inertial_number = q.at("inertial_number");
        r.transient_strain = q.at("transient_strain");
        r.averaged_strain = q.at("averaged_strain");
        r.drift_z = q.at("drift_z");
        r.mu_eff_error_blocking = q.at("mu_eff_error_blocking");
        r.correlation_strain = q.at("correlation_strain");
        r.samples = q.at("samples");
        r.reached_target = q.at("reached_target");
        r.compression_time = q.at("compression_time_ti");
        r.steps = q.at("steps");
        r.wall_seconds = q.at("wall_seconds");
        r.particle_steps_per_second = q.at("particle_steps_per_second");
      }
    catch (const nlohmann::json::exception &e)
      {
        throw InputError("The result file '" + dir + "/result.json' is "
                         "unreadable (" + e.what() + "). Fix: delete it; the "
                         "point then continues from its checkpoint.");
      }
    return true;
  }

  PointStatus run_point(const PlaneShearParameters &prm,
                        const std::string &dir, const PointControl &control,
                        PlaneShearResult &result)
  {
    prm.check("Plane shear");
    const auto log = [&](const std::string &line) {
      if (control.log)
        control.log(line);
      else
        std::cout << line << std::endl;
    };
    const std::string tag = "[" + prm.name() + "] ";
    // a point finished with these parameters is not run again (another
    // campaign on the same directory may have finished it)
    if (read_result(prm, dir, result))
      {
        log(tag + "finished before");
        return PointStatus::finished;
      }
    omp_set_num_threads(static_cast<int>(std::max(1u, control.threads)));
    fs::create_directories(dir);
    particles::Engine engine = make_point_engine(prm);
    const std::uint64_t hash = prm.physics_hash();
    const std::string checkpoint = dir + "/checkpoint";
    std::string phase = "compress";
    std::vector<ShearSample> samples;
    double wall_before = 0., compression_time = 0.;
    if (fs::exists(checkpoint))
      {
        const std::string state = particles::RunLoop::restore(
          engine, checkpoint, hash, "Point " + prm.name() + ": ");
        const nlohmann::json j = nlohmann::json::parse(state);
        phase = j.at("phase");
        wall_before = j.at("wall_seconds");
        compression_time = j.at("compression_time");
        for (const auto &q : j.at("samples"))
          samples.push_back({q[0], q[1], q[2], q[3], q[4]});
        log(tag + "continues from its checkpoint (" + phase + ", strain " +
            number(engine.strain()) + ")");
      }
    particles::RunSchedule schedule;
    schedule.checkpoint_seconds = control.checkpoint_seconds;
    schedule.progress_seconds = control.progress_seconds;
    // the checkpoint's state: the phase, the wall time over all sessions,
    // the compression time and the samples
    particles::RunLoop loop(
      engine, schedule, hash, checkpoint,
      [&]() {
        nlohmann::json j;
        j["phase"] = phase;
        j["wall_seconds"] = wall_before + loop.elapsed();
        j["compression_time"] = compression_time;
        nlohmann::json s = nlohmann::json::array();
        for (const auto &q : samples)
          s.push_back({q.strain, q.shear_stress, q.normal_stress,
                       q.volume_fraction, q.coordination});
        j["samples"] = s;
        return j.dump();
      },
      log);
    // the samples so far beside each checkpoint, to follow a long point
    loop.saved = [&]() {
      CsvWriter csv({"strain", "shear_stress_over_p", "normal_stress_over_p",
                     "mu_eff", "volume_fraction", "coordination"});
      for (const auto &q : samples)
        csv.add_row({q.strain, q.shear_stress, q.normal_stress,
                     q.shear_stress / q.normal_stress, q.volume_fraction,
                     q.coordination});
      csv.write(dir + "/samples.csv");
    };
    const double n = static_cast<double>(engine.particles().size());
    const double dt = engine.parameters().time_step;
    const double gdot = shear_rate(prm);
    const auto stopping = [&]() {
      return control.stop && control.stop->load();
    };

    if (phase == "compress")
      {
        if (compress(prm, engine, loop, stopping) ==
            particles::PhaseEnd::interrupted)
          return PointStatus::interrupted;
        compression_time = engine.time() / inertial_time;
        const particles::Measurement m = engine.measure();
        log(tag + "compressed to p in " + number(compression_time) +
            " t_i: volume fraction " + number(m.volume_fraction) +
            ", coordination " + number(m.coordination));
        start_shear(engine, gdot);
        phase = "shear";
        loop.save();
      }

    if (prm.engine == "lammps")
      {
        double seconds = 0.;
        std::uint64_t steps = 0;
        const bool done =
          shear_in_lammps(prm, engine, dir, stopping, control.stop_at_strain,
                          log, samples, result, seconds, steps);
        loop.saved();
        if (!done)
          {
            log(tag + "stopped; it continues after its last finished "
                      "LAMMPS segment");
            return PointStatus::interrupted;
          }
        result.compression_time = compression_time;
        result.steps = engine.steps() + steps;
        result.wall_seconds = wall_before + loop.elapsed();
        result.particle_steps_per_second =
          seconds > 0. ? steps * n / seconds : 0.;
        write_result(prm, dir, result);
        std::ostringstream o;
        o << tag << "mu_eff = " << std::setprecision(4) << result.mu_eff
          << " +- " << std::setprecision(2) << result.mu_eff_error
          << " over strain " << std::setprecision(3) << result.averaged_strain
          << " (LAMMPS, "
          << (result.reached_target ? "target reached" : "maximum strain")
          << "), volume fraction " << std::setprecision(4)
          << result.volume_fraction << ", I = " << std::setprecision(3)
          << result.inertial_number << ", "
          << particles::format_seconds(result.wall_seconds);
        log(o.str());
        return PointStatus::finished;
      }

    // the shear, one sample per chunk, until the stopping rule is met or
    // the run is stopped
    const std::uint64_t per_sample = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(prm.sample_strain / (gdot * dt))));
    const double strain_end = prm.transient_strain + prm.maximum_strain;
    const double strain_min = prm.transient_strain + prm.minimum_strain;
    particles::RunPhase shear;
    shear.steps = [&](std::uint64_t) { return per_sample; };
    shear.after = [&]() {
      samples.push_back(take_sample(engine));
      const double strain = samples.back().strain;
      if (!std::isfinite(samples.back().shear_stress))
        throw particles::NumericalBlowUp("Point " + prm.name() +
                                         ": the stress is not finite at "
                                         "strain " + number(strain));
      bool done = strain >= strain_end;
      PlaneShearResult now;
      bool analysed = false;
      if (samples.size() % 50 == 0 && strain >= strain_min)
        {
          now = analyse(prm, samples);
          analysed = true;
          done = done || now.reached_target;
        }
      if (done)
        {
          result = analysed ? now : analyse(prm, samples);
          return particles::StepOutcome::done;
        }
      if (strain >= control.stop_at_strain || stopping())
        return particles::StepOutcome::stop;
      return particles::StepOutcome::go_on;
    };
    shear.progress = [&]() {
      const double strain = samples.back().strain;
      const double speed = loop.particle_steps_per_second();
      // strain still needed: to the minimum, or, from the current
      // error, to the target (error ~ strain^-1/2)
      double needed = strain_min;
      std::string est;
      // MSER-5 keeps at least half of the samples after the
      // transient, so 70 of them leave the 32 the analysis needs
      if (strain >= prm.transient_strain + 70 * prm.sample_strain)
        try
          {
            const PlaneShearResult e = analyse(prm, samples);
            const double target = e.transient_strain +
              e.averaged_strain * std::pow(e.mu_eff_error / prm.target_error, 2);
            needed = std::min(strain_end, std::max(needed, target));
            std::ostringstream o;
            o << ", mu_eff " << std::setprecision(4) << e.mu_eff << " +- "
              << std::setprecision(2) << e.mu_eff_error;
            est = o.str();
          }
        catch (const std::invalid_argument &)
          {
            // too few steady samples yet for an estimate: none shown
          }
      const double left = std::max(0., needed - strain) / (gdot * dt) * n /
                          std::max(speed, 1.);
      std::ostringstream o;
      o << tag << "strain " << std::setprecision(3) << strain << est << ", "
        << std::setprecision(3) << speed << " particle-steps/s, ETA "
        << particles::format_seconds(left);
      return o.str();
    };
    if (loop.run(shear) == particles::PhaseEnd::interrupted)
      {
        log(tag + "stopped at strain " + number(samples.back().strain) +
            " with a checkpoint");
        return PointStatus::interrupted;
      }

    result.compression_time = compression_time;
    result.steps = engine.steps();
    result.wall_seconds = wall_before + loop.elapsed();
    result.particle_steps_per_second = loop.particle_steps_per_second();
    loop.save();
    write_result(prm, dir, result);
    std::ostringstream o;
    o << tag << "mu_eff = " << std::setprecision(4) << result.mu_eff << " +- "
      << std::setprecision(2) << result.mu_eff_error << " over strain "
      << std::setprecision(3) << result.averaged_strain << " ("
      << (result.reached_target ? "target reached" : "maximum strain")
      << "), volume fraction " << std::setprecision(4)
      << result.volume_fraction << ", I = " << std::setprecision(3)
      << result.inertial_number << ", " << particles::format_seconds(result.wall_seconds);
    log(o.str());
    return PointStatus::finished;
  }
} // namespace shearzone::calibration
