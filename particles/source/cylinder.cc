#include <shearzone/common/csv.h>
#include <shearzone/common/files.h>
#include <shearzone/common/parameters.h>
#include <shearzone/common/command.h>
#include <shearzone/particles/cylinder.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/lammps.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/run_loop.h>

#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

namespace shearzone::particles
{

  double wall_radius(const Engine &engine, const CylinderFrame &frame)
  {
    const Particles &p = engine.particles();
    double r_sum = 0.;
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.group[i] != 0)
        {
          r_sum += std::hypot(p.x[i].x - frame.cx, p.x[i].y - frame.cy) -
                   p.radius[i];
          ++n;
        }
    return n > 0 ? r_sum / n : frame.radius;
  }

  double radial_servo(Engine &engine, const CylinderFrame &frame,
                      const double length, const double pressure,
                      const double rate, double &radius)
  {
    Particles &p = engine.particles();
    double force = 0.;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.group[i] != 0)
        {
          const double dx = p.x[i].x - frame.cx, dy = p.x[i].y - frame.cy;
          force += (p.f[i].x * dx + p.f[i].y * dy) / std::hypot(dx, dy);
        }
    radius = wall_radius(engine, frame);
    const double sigma = force / (2. * M_PI * radius * length);
    const double ratio =
      1. + engine.parameters().time_step * rate * (sigma - pressure) / pressure;
    // every sphere, the packing with its wall: an affine radial strain, to
    // which the stress responds through all contacts at once (moving the
    // wall alone strains only its own contacts, and a servo fast enough for
    // the compression then oscillates from step to step in a large
    // cylinder)
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        p.x[i].x = frame.cx + ratio * (p.x[i].x - frame.cx);
        p.x[i].y = frame.cy + ratio * (p.x[i].y - frame.cy);
      }
    return sigma;
  }

  namespace
  {
    CylinderAngles angles_of(const CoarseGrainer &cg,
                             const geometry::SplitCylinder &geom,
                             const double V, const double ds,
                             const double wall_margin,
                             const double inertial_scale,
                             geometry::ZoneOnInterface *zone = nullptr)
    {
      const Grid2 u = cg.velocity();
      const Grid2 rate = shear_rate(u);
      CylinderAngles a;
      const geometry::ZoneOnInterface z = measure_zone(u, rate, geom, V, ds);
      if (zone)
        *zone = z;
      const double deg = 180. / M_PI;
      a.phi1 = z.phi1 * deg;
      a.phi2 = z.phi2 * deg;
      a.max_shear_rate = z.max_shear_rate;
      a.crosses = z.zero_crossing.has_value();
      if (a.crosses)
        {
          a.centre_phi1 = z.centre_phi1 * deg;
          a.centre_phi2 = z.centre_phi2 * deg;
        }
      // the stresses of the zone
      const ZoneStress st = zone_stress(cg, u);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      if (!st.normal.at(z.refraction_point[0], z.refraction_point[1],
                        a.normal_stress))
        a.normal_stress = nan;
      double sum[2] = {0., 0.}, sum_i[2] = {0., 0.};
      std::size_t count[2] = {0, 0};
      const double r_in = geom.radius() - wall_margin;
      for (unsigned int j = 0; j < u.ny; ++j)
        for (unsigned int i = 0; i < u.nx; ++i)
          {
            const std::size_t k = static_cast<std::size_t>(j) * u.nx + i;
            if (!rate.valid[k] || !st.friction.valid[k] ||
                rate.value[k] < 0.5 * z.max_shear_rate ||
                std::hypot(u.x(i), u.y(j)) > r_in)
              continue;
            const unsigned int m = geom.material({{u.x(i), u.y(j)}}) - 1;
            sum[m] += st.friction.value[k];
            sum_i[m] += rate.value[k] * inertial_scale /
                        std::sqrt(st.normal.value[k]);
            ++count[m];
          }
      a.zone_friction1 = count[0] > 0 ? sum[0] / count[0] : nan;
      a.zone_friction2 = count[1] > 0 ? sum[1] / count[1] : nan;
      a.zone_inertial1 = count[0] > 0 ? sum_i[0] / count[0] : nan;
      a.zone_inertial2 = count[1] > 0 ? sum_i[1] / count[1] : nan;
      return a;
    }

    /// Mean and standard error of the mean over blocks.
    std::pair<double, double> block_mean(const std::vector<double> &v)
    {
      double m = 0.;
      for (const double x : v)
        m += x;
      m /= v.size();
      double s = 0.;
      for (const double x : v)
        s += (x - m) * (x - m);
      const double err =
        v.size() > 1 ? std::sqrt(s / (v.size() - 1) / v.size()) : 0.;
      return {m, err};
    }
  } // namespace

  namespace
  {
    /// The native id (0..n-1) of LAMMPS atom @p id of a dump frame.
    std::size_t lammps_index(const DumpFrame &f, const double id,
                             const std::size_t n)
    {
      const auto k = static_cast<std::size_t>(id) - 1;
      if (!(id >= 1.) || k >= n)
        throw NumericalFailure("The LAMMPS dump at step " +
                               std::to_string(f.step) + " has the unknown "
                               "atom id " + std::to_string(id) + ".");
      return k;
    }
  } // namespace

  namespace
  {
    /// The engine of @p prm with the OpenMP threads it asks for set first.
    Engine make_engine_on_threads(const DemParameters &prm)
    {
      if (prm.run.threads > 0)
        omp_set_num_threads(prm.run.threads);
      return make_set_up_engine(prm);
    }

    /**
     * A split-cylinder run: its constants, the state between steps that a
     * checkpoint holds, and its phases as methods, run in order by run():
     * compression at rest on the radial servo, the materials and the wall
     * halves set in motion, the transient and the averaging window of the
     * shear, the analysis (angles, fields) and the final outputs.
     */
    class SplitCylinderRun
    {
    public:
      SplitCylinderRun(const DemParameters &prm, const std::string &complete);

      /// The phase table.
      void run()
      {
        if (prm.run.engine == "lammps")
          {
            // the steps in LAMMPS, then the same analysis and outputs
            if (!run_lammps())
              return;
          }
        else
          {
            compression();
            start_shear();
            shear_until(t_avg); // the transient
            shear_until(t_end); // the averaging window
          }
        analysis();
        final_outputs();
      }

      /// The analysis and outputs of the deck in @p deck_dir that ran
      /// elsewhere (`shearzone dem --import-lammps`).
      void run_imported(const std::string &deck_dir)
      {
        import_lammps(deck_dir);
        // the deck's input and log beside the analysis, for the record
        std::filesystem::create_directories(dir + "/lammps");
        for (const char *f : {"in.lammps", "log.lammps"})
          std::filesystem::copy_file(
            deck_dir + "/" + f, dir + "/lammps/" + f,
            std::filesystem::copy_options::overwrite_existing);
        analysis();
        final_outputs();
      }

    private:
      const DemParameters &prm;
      const SplitCylinderParameters &cp;
      const ParticleParameters &pp;
      Engine engine;
      const CylinderFrame frame;
      // pressure, servo rate, mean diameter, inertial time, wall speed,
      // time step, free spheres
      const double p, g, d, ti, V, dt, n_free;
      // grid spacing and kernel width of the coarse-graining (m)
      const double h, w;
      const double alpha;
      const std::uint64_t hash;
      const std::string &compressed;
      /// the complete parameters (parameters.prm, the deck's shearzone.prm)
      const std::string complete_text;
      bool had_partial = false, compressed_before = false;
      std::optional<RunOutput> out;
      std::string dir;
      std::optional<RunLoop> loop;

      // the state of the run between steps, in the checkpoint
      bool shearing = false;
      double t_compressed = 0., t_start = 0., extent = 0.;
      double radius_sum = 0., sigma_sum = 0.;
      std::size_t n_samples = 0;
      /// the mean axial velocity of each sphere over the window, by id
      std::vector<double> vz_sum;
      /// the whole window, then the blocks
      std::vector<CoarseGrainer> grainers;
      /// the whole series so far, its header included
      std::string series;

      // between steps, not in the checkpoint (recomputed)
      double radius = 0., sigma = 0.;
      double t_avg = 0., t_end = 0.;
      double wall_at_shear = 0., frac_at_shear = 0.;
      SeriesFile series_file;
      std::vector<Vec3> centred;

      double elapsed() const { return loop->elapsed(); }
      CoarseGrainer grainer() const
      {
        return CoarseGrainer(-extent, extent, -extent, extent, h, w, cp.length);
      }
      void check_servo_gain() const;
      /// the spheres (positions and radii over @p r, material, group; with
      /// their mean axial velocity over the window) into @p file
      void write_spheres(const std::string &file, double r,
                         bool with_velocity) const;
      void restore(const std::string &file, std::uint64_t file_hash);
      std::string state() const;
      void sample(const std::string &row);
      /// one coarse-graining sample at @p time: the spheres of @p q (their
      /// velocities, masses, radii, groups, ids) at the positions
      /// @p x_centred relative to the axis, their contact stresses
      /// @p stresses, the wall radius @p r_wall and sigma_rr @p sigma_rr,
      /// into the window, its block, the spheres' mean axial velocities and
      /// the radius and stress sums
      void add_sample(double time, const std::vector<Vec3> &x_centred,
                      const Particles &q,
                      const std::vector<std::array<double, 6>> &stresses,
                      double r_wall, double sigma_rr);
      /// one step: the engine, then the radial servo
      void advance(std::uint64_t n);

      void compression();
      void start_shear();
      /// the deck into DIR/lammps and LAMMPS on it (false: the deck only,
      /// with `LAMMPS command = none`; the directory is committed without
      /// a summary)
      bool run_lammps();
      /// the series, the coarse-graining samples and the final state of the
      /// LAMMPS run in @p deck_dir, as the native phases leave them
      void import_lammps(const std::string &deck_dir);
      /// the positions, velocities, spins, forces and materials of a
      /// LAMMPS dump (ids = native id + 1) into the engine, its clock at
      /// the dump's step and time
      void load_state(const std::string &file);
      /// the shear's times from its start t_start (t_avg, t_end), checked
      /// against End time
      void shear_times();
      // the LAMMPS run's steps, loop seconds and processes (0: native)
      LammpsLoopTimes lammps_times;
      void shear_until(double t);
      void analysis();
      void final_outputs();

      // the results of the analysis, for the final outputs
      double r_mean = 0.;
      CylinderAngles all;
      /// the whole window's zone: its refraction and centre-line points (m)
      geometry::ZoneOnInterface all_zone;
      std::vector<double> b1, b2, c1, c2, f1, f2, i1, i2;
      /// each block's refraction point and centre-line point (of the
      /// blocks where u changes sign on the interface): interface
      /// coordinate s / R, for their block errors
      std::vector<double> point_s, centre_s;
      CylinderAngles first_half, second_half;
    };

    SplitCylinderRun::SplitCylinderRun(const DemParameters &prm_,
                                       const std::string &complete)
      : prm(prm_), cp(prm_.cylinder), pp(prm_.particles),
        engine(make_engine_on_threads(prm_)), frame(cylinder_frame(prm_)),
        p(prm_.pressure.pressure), g(prm_.pressure.servo_rate),
        d(pp.min_radius * (1. + pp.radius_ratio)),
        ti(d * std::sqrt(pp.density / p)),
        V(cp.wall_speed > 0. ?
            cp.wall_speed :
            10. * cp.target_inertial_number * std::sqrt(p / pp.density)),
        dt(engine.parameters().time_step),
        n_free(static_cast<double>(engine.particles().n_free())),
        h(cp.grid_spacing * d), w(cp.kernel_width * d),
        alpha(cp.interface_angle * M_PI / 180.), hash(prm_.physics_hash()),
        compressed(cp.compressed_state), complete_text(complete),
        vz_sum(engine.particles().size(), 0.)
    {
      check_servo_gain();
      // a restart continues in the interrupted run's DIR.partial (its
      // snapshot_start.h5 and log kept); a fresh run starts it empty
      const bool restarted = !prm.output.restart_file.empty();
      out.emplace(prm.output, restarted);
      had_partial = out->continued();
      dir = out->path();
      // the initial placement (the engine before a checkpoint is read)
      if (!had_partial || !std::filesystem::exists(dir + "/snapshot_start.h5"))
        write_snapshot(engine, dir + "/snapshot_start.h5");
      std::cout << "dem: split cylinder, " << engine.particles().n_free()
                << " spheres, " << engine.particles().size() - n_free
                << " wall spheres, radius " << frame.radius / pp.min_radius
                << " r_min before the compression, length "
                << cp.length / pp.min_radius << " r_min, time step " << dt
                << " s, t_i = " << ti << " s" << std::endl;
      series = CsvWriter::header({"time", "phase", "wall_displacement_over_d",
                                  "sigma_rr_over_p", "radius_over_rmin",
                                  "kinetic_energy"});
      RunSchedule schedule;
      schedule.checkpoint_steps =
        static_cast<std::uint64_t>(prm.output.checkpoint_interval);
      schedule.progress_seconds = prm.output.progress_interval;
      loop.emplace(engine, schedule, hash, checkpoint_file_name(prm.output),
                   [this]() { return state(); },
                   [](const std::string &line) { std::cout << line << std::endl; });
      try
        {
          if (restarted)
            restore(prm.output.restart_file, hash);
          else if (!compressed.empty() && std::filesystem::exists(compressed))
            {
              restore(compressed, prm.compression_hash());
              if (!shearing)
                throw InputError("The compressed state '" + compressed +
                                 "' was not written at the end of a "
                                 "compression. Fix: remove it, or name another "
                                 "file in 'Split cylinder/Compressed state'.");
              compressed_before = true;
            }
        }
      catch (const InputError &)
        {
          // refused input leaves no output directory behind (but an
          // interrupted run's, to be restarted from an intact checkpoint)
          if (!had_partial)
            out->discard();
          throw;
        }
      out->write_parameters(complete);
      {
        // what the interrupted run left that this one writes anew
        std::error_code ec;
        for (const char *f : {"angles.csv", "fields.csv",
                              "fields.h5", "fields.xdmf", "spheres.csv",
                              "snapshot_end.h5", "snapshots.xdmf"})
          std::filesystem::remove(dir + "/" + f, ec);
      }
      // the series so far (a checkpoint's), then each row as it is sampled
      series_file.open(dir + "/timeseries.csv", series);
      // the wall's inner radius (also that of a restored state)
      radius = wall_radius(engine, frame);
    }

    void SplitCylinderRun::write_spheres(const std::string &file,
                                         const double r,
                                         const bool with_velocity) const
    {
      const Particles &q = engine.particles();
      std::vector<std::string> header{"x_over_R", "y_over_R", "radius_over_R",
                                      "material", "group"};
      if (with_velocity)
        header.push_back("mean_vz_over_V");
      CsvWriter f(header);
      for (std::size_t i = 0; i < q.size(); ++i)
        {
          std::vector<CsvCell> row{(q.x[i].x - frame.cx) / r,
                                   (q.x[i].y - frame.cy) / r, q.radius[i] / r,
                                   static_cast<long long>(q.material[i]),
                                   static_cast<long long>(q.group[i])};
          if (with_velocity)
            row.push_back(vz_sum[q.id[i]] / n_samples / V);
          f.add_row(row);
        }
      f.write(file);
    }

    void SplitCylinderRun::check_servo_gain() const
    {
      // the servo's loop gain per step, dt g kappa with kappa the contacts'
      // stiffness at the pressure over p d (linear: k_n / (p d); Hertz: the
      // tangent stiffness where the force of two mean spheres is p d^2)
      const auto &law = prm.contact.law;
      double k = law.normal_stiffness;
      if (law.normal_law == NormalLaw::hertz)
        {
          const double reff = 0.25 * d;
          const double overlap =
            std::pow(p * d * d / (law.normal_stiffness * std::sqrt(reff)), 2. / 3.);
          k = 1.5 * law.normal_stiffness * std::sqrt(reff * overlap);
        }
      const double gain = dt * g * k / (p * d);
      if (gain > 1.)
        throw InputError(
          "The radial servo would oscillate: its loop gain per step dt g "
          "kappa = " + std::to_string(gain) + " exceeds 1 (dt = " +
          std::to_string(dt) + " s, g = " + std::to_string(g) + " 1/s, "
          "kappa = " + std::to_string(k / (p * d)) + "). Fix: 'Servo rate' "
          "in subsection 'Pressure control' at most " +
          std::to_string(g / gain) + " 1/s, or a smaller 'Time step'.");
    }

    void SplitCylinderRun::restore(const std::string &file,
                                   const std::uint64_t file_hash)
    {
      const std::string text = RunLoop::restore(engine, file, file_hash);
      try
        {
          const nlohmann::json j = nlohmann::json::parse(text);
          shearing = j.at("shearing");
          t_compressed = j.at("t_compressed");
          t_start = j.at("t_start");
          extent = j.at("extent");
          radius_sum = j.at("radius_sum");
          sigma_sum = j.at("sigma_sum");
          n_samples = j.at("n_samples");
          vz_sum = j.at("vz_sum").get<std::vector<double>>();
          series = j.at("series").get<std::string>();
          if (shearing)
            for (const auto &gr : j.at("grainers"))
              {
                grainers.push_back(grainer());
                grainers.back().restore(gr.at("sums").get<std::vector<double>>(),
                                        gr.at("snapshots"));
              }
        }
      catch (const std::exception &e)
        {
          throw InputError("The checkpoint '" + file +
                           "' does not hold a split-cylinder state (" +
                           e.what() + "). Fix: restart from a checkpoint "
                           "of this scene.");
        }
      std::cout << "dem: restarted from '" << file << "' at t = "
                << engine.time() << " s ("
                << (shearing ? "shear" : "compression") << ")" << std::endl;
    }

    std::string SplitCylinderRun::state() const
    {
      nlohmann::json j;
      j["shearing"] = shearing;
      j["t_compressed"] = t_compressed;
      j["t_start"] = t_start;
      j["extent"] = extent;
      j["radius_sum"] = radius_sum;
      j["sigma_sum"] = sigma_sum;
      j["n_samples"] = n_samples;
      j["vz_sum"] = vz_sum;
      j["series"] = series;
      nlohmann::json gs = nlohmann::json::array();
      for (const auto &gr : grainers)
        gs.push_back({{"sums", gr.sums()}, {"snapshots", gr.snapshots()}});
      j["grainers"] = gs;
      return j.dump();
    }

    void SplitCylinderRun::sample(const std::string &row)
    {
      series += row;
      series_file.append(row);
    }

    void SplitCylinderRun::advance(const std::uint64_t n)
    {
      for (std::uint64_t k = 0; k < n; ++k)
        {
          engine.step();
          sigma = radial_servo(engine, frame, cp.length, p, g, radius);
        }
    }

    void SplitCylinderRun::add_sample(
      const double time, const std::vector<Vec3> &x_centred,
      const Particles &q, const std::vector<std::array<double, 6>> &stresses,
      const double r_wall, const double sigma_rr)
    {
      const unsigned int b = std::min<unsigned int>(
        cp.blocks - 1,
        static_cast<unsigned int>(cp.blocks * (time - t_avg) / (t_end - t_avg)));
      grainers[0].add(x_centred, q.v, q.mass, q.radius, q.group, &stresses);
      grainers[1 + b].add(x_centred, q.v, q.mass, q.radius, q.group, &stresses);
      for (std::size_t i = 0; i < q.size(); ++i)
        vz_sum[q.id[i]] += q.v[i].z;
      radius_sum += r_wall;
      sigma_sum += sigma_rr;
      ++n_samples;
    }

    // 1. compression at rest to p on the radial servo, until sigma_rr is
    // within 2 % of p and the kinetic energy per sphere below 1e-6 p d^3
    // (checked every 100 steps), after at least one servo time
    void SplitCylinderRun::compression()
    {
      const double ke_limit = 1e-6 * n_free * p * d * d * d;
      RunPhase phase;
      phase.finished = [&]() { return shearing; };
      phase.advance = [&](const std::uint64_t n) { advance(n); };
      phase.after = [&]() {
        if (engine.steps() % 100 != 0)
          return StepOutcome::go_on;
        const double ke = engine.measure().kinetic_energy;
        if (engine.steps() % prm.output.sample_interval == 0)
          {
            sample(CsvWriter::line({engine.time(), std::string("compress"),
                                    0., sigma / p, radius / pp.min_radius,
                                    ke}));
          }
        if (engine.time() > 1. / g && std::fabs(sigma / p - 1.) < 0.02 &&
            ke < ke_limit)
          {
            shearing = true;
            return StepOutcome::done;
          }
        if (engine.time() > prm.run.end_time)
          throw NumericalBlowUp(
            "The split cylinder did not settle at the pressure before "
            "'End time' (sigma_rr/p = " + std::to_string(sigma / p) +
            ", kinetic energy " + std::to_string(ke) + " J). Fix: a "
            "larger 'End time', or a larger 'Servo rate' in subsection "
            "'Pressure control'.");
        return StepOutcome::go_on;
      };
      phase.progress = [&]() {
        // no estimate of the time left: the settling time is not known in
        // advance (at most 'End time')
        std::ostringstream o;
        o << "dem: compression, t = " << std::setprecision(3)
          << engine.time() / ti << " t_i, radius " << radius / pp.min_radius
          << " r_min, sigma_rr/p " << sigma / p << ", kinetic energy "
          << engine.measure().kinetic_energy / ke_limit
          << " of the limit, " << format_seconds(elapsed()) << " so far";
        return o.str();
      };
      loop->run(phase);
    }

    // 2. materials by the side of the interface at the compressed radius;
    // 3. the wall halves along the axis, +V/2 above, -V/2 below
    void SplitCylinderRun::start_shear()
    {
      if (grainers.empty() && !compressed.empty() && !compressed_before &&
          !std::filesystem::exists(compressed))
        {
          // the compressed state, for the runs that share it
          loop->save_to(compressed, prm.compression_hash());
          std::cout << "dem: compressed state written to '" << compressed
                    << "'" << std::endl;
        }
      if (grainers.empty())
        {
          t_compressed = engine.time();
          std::cout << "dem: compressed to p in " << t_compressed / ti
                    << " t_i: radius " << radius / pp.min_radius << " r_min, "
                    << (compressed_before ? "read from the compressed state" :
                                            format_seconds(elapsed()))
                    << std::endl;
          const geometry::SplitCylinder geom(radius, alpha,
                                             cp.interface_offset * radius);
          Particles &q = engine.particles();
          // the materials by the side of the interface now, or as they
          // were placed and compressed (Preparation = own materials)
          if (cp.preparation == "first material")
            for (std::size_t i = 0; i < q.size(); ++i)
              q.material[i] =
                geom.material({{q.x[i].x - frame.cx, q.x[i].y - frame.cy}}) == 1 ? 0 : 1;
          write_spheres(dir + "/spheres_shear_start.csv", radius, false);
          engine.walls()[0].velocity = {0., 0., 0.5 * V};
          engine.walls()[1].velocity = {0., 0., -0.5 * V};
          t_start = engine.time();
          extent = radius + 2. * w;
          grainers.assign(cp.blocks + 1, grainer());
        }
      shear_times();
      // the rate of this session's shearing (not of the compression, nor
      // of a run before a restart), for the time to go
      wall_at_shear = elapsed();
      frac_at_shear = (engine.time() - t_start) / (t_end - t_start);
    }

    void SplitCylinderRun::shear_times()
    {
      t_avg = t_start + cp.transient_displacement * d / V;
      t_end = t_avg + cp.averaging_displacement * d / V;
      if (t_end > prm.run.end_time)
        throw InputError("The split cylinder needs a simulated time of " +
                         std::to_string(t_end) + " s (compression " +
                         std::to_string(t_start) + " s, then a wall "
                         "displacement of " +
                         std::to_string(cp.transient_displacement +
                                        cp.averaging_displacement) +
                         " d at V = " + std::to_string(V) + " m/s), beyond "
                         "'End time' = " + std::to_string(prm.run.end_time) +
                         " s. Fix: a larger 'End time' in subsection 'Run'.");
    }

    // the shear to the simulated time @p t: the series every 'Sample
    // interval' steps, and inside the averaging window (from t_avg) the
    // coarse-graining every 'Split cylinder/Sample interval' steps
    void SplitCylinderRun::shear_until(const double t)
    {
      RunPhase phase;
      phase.finished = [&]() { return engine.time() >= t; };
      phase.advance = [&](const std::uint64_t n) { advance(n); };
      phase.after = [&]() {
        const double disp = (engine.time() - t_start) * V / d;
        if (engine.steps() % prm.output.sample_interval == 0)
          {
            sample(CsvWriter::line({engine.time(), std::string("shear"), disp,
                                    sigma / p, radius / pp.min_radius,
                                    engine.measure().kinetic_energy}));
          }
        if (engine.time() >= t_avg && engine.steps() % cp.sample_interval == 0)
          {
            const Particles &q = engine.particles();
            centred.resize(q.size());
            for (std::size_t i = 0; i < q.size(); ++i)
              centred[i] = {q.x[i].x - frame.cx, q.x[i].y - frame.cy, q.x[i].z};
            add_sample(engine.time(), centred, q, engine.sphere_stresses(),
                       radius, sigma);
          }
        return StepOutcome::go_on;
      };
      phase.progress = [&]() {
        const double disp = (engine.time() - t_start) * V / d;
        const double frac = (engine.time() - t_start) / (t_end - t_start);
        std::ostringstream o;
        o << "dem: wall displacement " << std::setprecision(3) << disp
          << " d of " << cp.transient_displacement + cp.averaging_displacement
          << " (" << 100. * frac << "%), sigma_rr/p " << sigma / p << ", ETA "
          << format_seconds(RunLoop::time_to_go(frac, frac_at_shear,
                                                elapsed() - wall_at_shear));
        return o.str();
      };
      loop->run(phase);
    }

    bool SplitCylinderRun::run_lammps()
    {
      const std::string deck_dir = dir + "/lammps";
      const CylinderDeck deck =
        write_cylinder_deck(engine, prm, frame, deck_dir, complete_text);
      const std::string final_deck =
        output_directory_name(prm.output.directory) + "/lammps";
      if (prm.run.lammps_command == "none")
        {
          out->commit();
          std::cout << "dem: LAMMPS deck of " << deck.n_total
                    << " spheres written to '" << final_deck
                    << "' (LAMMPS command = none). Run it there as its "
                       "in.lammps says, then analyse it with `shearzone dem "
                       "--import-lammps " << final_deck
                    << " --set Output/Directory=OUT`." << std::endl;
          return false;
        }
      const std::string screen = deck_dir + "/screen.txt";
      std::cout << "dem: LAMMPS on " << prm.run.processes
                << " process(es) in '" << final_deck << "'" << std::endl;
      const LammpsRun run = particles::run_lammps(prm.run.lammps_command, prm.run.processes,
                                       deck_dir, "in.lammps", "log.lammps", screen);
      const ProcessResult &r = run.result;
      if (!r.ok())
        explain_lammps_failure(
          run, deck_dir, "log.lammps", screen, "LAMMPS",
          "'LAMMPS command' in subsection 'Run' naming an executable on the "
          "PATH" +
            (prm.run.processes > 1 ? std::string(", and mpirun installed") :
                                     std::string()) +
            ".");
      std::cout << "dem: LAMMPS done in " << format_seconds(r.wall_seconds)
                << " (" << run.line << ")" << std::endl;
      import_lammps(deck_dir);
      return true;
    }

    void SplitCylinderRun::load_state(const std::string &file)
    {
      DumpReader reader(file);
      DumpFrame f;
      Particles &p = engine.particles();
      const std::size_t n = p.size();
      if (!reader.next(f) || f.size() != n)
        throw NumericalFailure("The LAMMPS state '" + file +
                               "' is missing or incomplete.");
      std::vector<std::size_t> at(n);
      for (std::size_t i = 0; i < n; ++i)
        at[p.id[i]] = i;
      const auto &id = f.column("id"), &type = f.column("type");
      const std::array<std::string, 12> names{
        {"x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "fx",
         "fy", "fz"}};
      std::array<const std::vector<double> *, 12> c;
      for (std::size_t a = 0; a < names.size(); ++a)
        c[a] = &f.column(names[a]);
      const auto col = [&](const std::size_t a, const std::size_t r) {
        return (*c[a])[r];
      };
      for (std::size_t r = 0; r < n; ++r)
        {
          const std::size_t i = at[lammps_index(f, id[r], n)];
          p.x[i] = {col(0, r) + frame.cx, col(1, r) + frame.cy, col(2, r)};
          p.v[i] = {col(3, r), col(4, r), col(5, r)};
          p.w[i] = {col(6, r), col(7, r), col(8, r)};
          p.f[i] = {col(9, r), col(10, r), col(11, r)};
          p.material[i] = static_cast<std::uint32_t>(type[r]) - 1;
        }
      engine.set_clock(f.time, f.step);
    }

    void SplitCylinderRun::import_lammps(const std::string &deck_dir)
    {
      const std::string log = deck_dir + "/log.lammps";
      const CylinderDeck deck = read_cylinder_deck(deck_dir);
      const Particles &p0 = engine.particles();
      if (deck.n_total != p0.size() || deck.n_free != p0.n_free())
        throw InputError("The deck in '" + deck_dir + "' holds " +
                         std::to_string(deck.n_total) + " spheres, these "
                         "parameters make " + std::to_string(p0.size()) +
                         ". Fix: import with the deck's own parameters "
                         "(its shearzone.prm).");
      const auto unsettled = lammps_marker(log, "unsettled");
      if (!unsettled.empty())
        throw NumericalBlowUp(
          "The split cylinder did not settle at the pressure before 'End "
          "time' in LAMMPS (sigma_rr/p = " +
          std::to_string(unsettled.at("sigma")) + ", kinetic energy " +
          std::to_string(unsettled.at("kinetic_energy")) + " J). Fix: a "
          "larger 'End time', or a larger 'Servo rate' in subsection "
          "'Pressure control'.");
      const auto compressed_at = lammps_marker(log, "compressed");
      if (compressed_at.empty())
        {
          check_lammps_log(log, "shearzone: compressed");
          throw NumericalFailure("The LAMMPS log '" + log + "' does not say "
                                 "where the compression ended.");
        }
      t_compressed = t_start = compressed_at.at("time");
      radius = compressed_at.at("radius");
      sigma = compressed_at.at("sigma");
      shearing = true;
      // the shear's times, End time checked as the native run checks it
      shear_times();
      check_lammps_log(log, "shearzone: finished");
      std::cout << "dem: compressed to p in " << t_compressed / ti
                << " t_i (LAMMPS): radius " << radius / pp.min_radius
                << " r_min" << std::endl;
      extent = radius + 2. * w;
      grainers.assign(cp.blocks + 1, grainer());
      // the spheres when the shear starts, as the native run writes them
      load_state(deck_dir + "/shear_start.dump");
      write_spheres(dir + "/spheres_shear_start.csv", radius, false);

      // the series: compression, then shear rows (fix print)
      {
        std::ifstream in(deck_dir + "/series.txt");
        if (!in)
          throw NumericalFailure("The LAMMPS series '" + deck_dir +
                                 "/series.txt' is missing.");
        std::string row;
        // fix print also prints at the set-up of each run: the row of step
        // 0 and a repeat of a run's last row, which the native series has
        // not
        double last = 0.;
        while (std::getline(in, row))
          {
            if (row.empty() || row[0] == '#')
              continue;
            std::istringstream r(row);
            double t, disp, s_p, r_min, ke;
            std::string phase;
            if (!(r >> t >> phase >> disp >> s_p >> r_min >> ke) ||
                !std::isfinite(s_p) || !std::isfinite(ke))
              throw NumericalFailure("A bad row in the LAMMPS series '" +
                                     deck_dir + "/series.txt': " + row);
            if (t <= last)
              continue;
            last = t;
            sample(CsvWriter::line({t, phase, disp, s_p, r_min, ke}));
          }
      }
      // the servo's wall radius and sigma_rr at each sample
      std::map<std::uint64_t, std::pair<double, double>> servo;
      {
        std::ifstream in(deck_dir + "/cg_series.txt");
        std::string row;
        while (std::getline(in, row))
          {
            if (row.empty() || row[0] == '#')
              continue;
            std::istringstream r(row);
            std::uint64_t step;
            double rw, sg;
            if (!(r >> step >> rw >> sg) || !std::isfinite(rw) ||
                !std::isfinite(sg))
              throw NumericalFailure("A bad row in '" + deck_dir +
                                     "/cg_series.txt': " + row);
            servo[step] = {rw, sg};
          }
      }
      // the spheres by id (LAMMPS id - 1): groups, masses and radii of
      // the native set-up (the wall's own masses, not the heavy ones)
      Particles q;
      const std::size_t n = p0.size();
      q.x.assign(n, Vec3{});
      q.v.assign(n, Vec3{});
      q.radius.assign(n, 0.);
      q.mass.assign(n, 0.);
      q.group.assign(n, 0);
      q.id.assign(n, 0);
      for (std::size_t i = 0; i < n; ++i)
        {
          const std::size_t k = p0.id[i];
          q.radius[k] = p0.radius[i];
          q.mass[k] = p0.mass[i];
          q.group[k] = p0.group[i];
          q.id[k] = k;
        }
      std::vector<std::array<double, 6>> stresses(n);
      DumpReader reader(deck_dir + "/cg.dump");
      DumpFrame f;
      while (reader.next(f))
        {
          if (f.size() != n)
            throw NumericalFailure(
              "The LAMMPS dump at step " + std::to_string(f.step) + " holds " +
              std::to_string(f.size()) + " atoms of " + std::to_string(n) +
              " (atoms lost).");
          if (!(f.time >= t_avg - 1e-9 * dt))
            continue;
          const auto &id = f.column("id"), &x = f.column("x"),
                     &y = f.column("y"), &z = f.column("z"),
                     &vx = f.column("vx"), &vy = f.column("vy"),
                     &vz = f.column("vz");
          std::array<const std::vector<double> *, 6> sa;
          for (int a = 0; a < 6; ++a)
            sa[a] = &f.column("c_sa[" + std::to_string(a + 1) + "]");
          for (std::size_t r = 0; r < n; ++r)
            {
              const std::size_t k = lammps_index(f, id[r], n);
              q.x[k] = {x[r], y[r], z[r]};
              q.v[k] = {vx[r], vy[r], vz[r]};
              // LAMMPS's per-atom stress is minus the virial, -(1/2) sum
              // del (x) f, in the order xx yy zz xy xz yz, with
              // xy = del_x f_y, xz = del_x f_z, yz = del_y f_z (not
              // symmetrised); the native one is compression positive in
              // Voigt order xx yy zz yz xz xy
              stresses[k] = {{-(*sa[0])[r], -(*sa[1])[r], -(*sa[2])[r],
                              -(*sa[5])[r], -(*sa[4])[r], -(*sa[3])[r]}};
            }
          const auto it = servo.find(f.step);
          if (it == servo.end())
            throw NumericalFailure("The LAMMPS servo series '" + deck_dir +
                                   "/cg_series.txt' has no row at step " +
                                   std::to_string(f.step) + ".");
          add_sample(f.time, q.x, q, stresses, it->second.first,
                     it->second.second);
        }
      // the final state into the engine, for spheres.csv and the snapshot
      load_state(deck_dir + "/final.dump");
      lammps_times = lammps_loop_times(log);
      std::cout << "dem: LAMMPS run imported from '" << deck_dir << "': "
                << lammps_times.steps << " steps in "
                << format_seconds(lammps_times.seconds) << " on "
                << lammps_times.processes << " process(es), " << n_samples
                << " samples in the window" << std::endl;
    }

    // the angles of the whole window, of its blocks and of its halves;
    // angles.csv and the fields
    void SplitCylinderRun::analysis()
    {
      const CoarseGrainer &total = grainers[0];
      const std::vector<CoarseGrainer> blocks(grainers.begin() + 1, grainers.end());
      if (n_samples < cp.blocks)
        throw InputError("The averaging window holds " +
                         std::to_string(n_samples) + " samples, fewer than the "
                         "blocks. Fix: a smaller 'Sample interval' or a larger "
                         "'Averaging displacement' in subsection 'Split "
                         "cylinder'.");
      r_mean = radius_sum / n_samples;
      const geometry::SplitCylinder geom(r_mean, alpha, cp.interface_offset * r_mean);
      const auto measure = [&](const CoarseGrainer &cg,
                               geometry::ZoneOnInterface *zone = nullptr) {
        return angles_of(cg, geom, V, 0.25 * h, 3. * w,
                         d * std::sqrt(pp.density), zone);
      };
      all = measure(total, &all_zone);
      std::vector<CylinderAngles> per_block;
      for (const auto &b : blocks)
        {
          geometry::ZoneOnInterface z;
          per_block.push_back(measure(b, &z));
          point_s.push_back(geom.interface_coordinate(z.refraction_point) /
                            r_mean);
          if (z.zero_crossing)
            centre_s.push_back(geom.interface_coordinate(*z.zero_crossing) /
                               r_mean);
        }
      // steady state: the first against the second half of the window
      CoarseGrainer first = blocks.front(), second = blocks.back();
      const std::size_t half = blocks.size() / 2;
      for (std::size_t k = 1; k < half; ++k)
        first.merge(blocks[k]);
      for (std::size_t k = half; k + 1 < blocks.size(); ++k)
        second.merge(blocks[k]);
      first_half = measure(first);
      second_half = measure(second);

      CsvWriter angles({"window", "phi1_deg", "phi2_deg", "centre_phi1_deg",
                        "centre_phi2_deg", "crosses", "max_shear_rate",
                        "normal_stress_over_p", "zone_friction1",
                        "zone_friction2", "zone_inertial1",
                        "zone_inertial2"});
      const auto row = [&](const std::string &name, const CylinderAngles &a) {
        angles.add_row({name, a.phi1, a.phi2, a.centre_phi1, a.centre_phi2,
                        static_cast<long long>(a.crosses ? 1 : 0),
                        a.max_shear_rate, a.normal_stress / p,
                        a.zone_friction1, a.zone_friction2, a.zone_inertial1,
                        a.zone_inertial2});
      };
      row("all", all);
      row("first half", first_half);
      row("second half", second_half);
      for (std::size_t k = 0; k < per_block.size(); ++k)
        {
          row("block " + std::to_string(k), per_block[k]);
          b1.push_back(per_block[k].phi1);
          b2.push_back(per_block[k].phi2);
          c1.push_back(per_block[k].centre_phi1);
          c2.push_back(per_block[k].centre_phi2);
          f1.push_back(per_block[k].zone_friction1);
          f2.push_back(per_block[k].zone_friction2);
          i1.push_back(per_block[k].zone_inertial1);
          i2.push_back(per_block[k].zone_inertial2);
        }
      angles.write(dir + "/angles.csv");
      {
        const Grid2 u = total.velocity(), rate = shear_rate(u),
                    phi = total.volume_fraction();
        const ZoneStress st = zone_stress(total, u);
        CsvWriter f({"x_over_R", "y_over_R", "u_over_V", "shear_rate_ti",
                     "volume_fraction", "pressure_over_p",
                     "normal_stress_over_p", "shear_stress_over_p", "friction",
                     "valid"});
        for (unsigned int j = 0; j < u.ny; ++j)
          for (unsigned int i = 0; i < u.nx; ++i)
            {
              const std::size_t k = static_cast<std::size_t>(j) * u.nx + i;
              f.add_row({u.x(i) / r_mean, u.y(j) / r_mean, u.value[k] / V,
                         rate.value[k] * ti, phi.value[k],
                         st.pressure.value[k] / p, st.normal.value[k] / p,
                         st.shear.value[k] / p,
                         st.friction.valid[k] ? st.friction.value[k] : 0.,
                         static_cast<long long>(u.valid[k] && rate.valid[k] ?
                                                  1 :
                                                  0)});
            }
        f.write(dir + "/fields.csv");
        // the same fields for ParaView, in the units of fields.csv
        const auto scaled = [](Grid2 g, const double factor) {
          for (double &x : g.value)
            x *= factor;
          return g;
        };
        // and each block's velocity and shear rate, for the standard error
        // of the velocity at a node; with its volume fraction and snapshot
        // count, which (one density: mass = density x volume) weight the
        // blocks' velocities into the whole window's, u = sum_b n_b phi_b
        // u_b / sum_b n_b phi_b where every block is valid
        std::vector<GridBlock> block_fields;
        for (const auto &b : blocks)
          {
            const Grid2 ub = b.velocity();
            block_fields.push_back(
              {b.snapshots(),
               {{"u_over_V", scaled(ub, 1. / V)},
                {"shear_rate_ti", scaled(shear_rate(ub), ti)},
                {"volume_fraction", b.volume_fraction()}}});
          }
        write_grid_fields({{"u_over_V", scaled(u, 1. / V)},
                           {"shear_rate_ti", scaled(rate, ti)},
                           {"volume_fraction", phi},
                           {"pressure_over_p", scaled(st.pressure, 1. / p)},
                           {"normal_stress_over_p", scaled(st.normal, 1. / p)},
                           {"shear_stress_over_p", scaled(st.shear, 1. / p)},
                           {"friction", st.friction}},
                          dir, "fields", r_mean, block_fields);
      }
    }

    // the spheres with their mean axial velocity, the end snapshot,
    // summary.json, the pictures; the directory committed
    void SplitCylinderRun::final_outputs()
    {
      series_file.close();
      {
        // the spheres at the end, with their mean axial velocity over the
        // window (the paper's Fig. 1b marks the slow ones)
        write_spheres(dir + "/spheres.csv", r_mean, true);
      }
      write_snapshot(engine, dir + "/snapshot_end.h5");
      write_xdmf({{"snapshot_start.h5", 0., engine.particles().size()},
                  {"snapshot_end.h5", engine.time(), engine.particles().size()}},
                 dir + "/snapshots.xdmf");

      nlohmann::json j;
      j["spheres"] = engine.particles().n_free();
      j["wall_spheres"] = engine.particles().size() - engine.particles().n_free();
      j["R_over_Rmin"] = r_mean / pp.min_radius;
      j["length_over_Rmin"] = cp.length / pp.min_radius;
      j["wall_speed"] = V;
      j["mean_diameter"] = d;
      j["inertial_time"] = ti;
      j["sigma_rr_over_p"] = sigma_sum / n_samples / p;
      j["compression_time_ti"] = t_compressed / ti;
      j["averaged_wall_displacement_over_d"] = cp.averaging_displacement;
      j["samples"] = n_samples;
      // the zone's inertial number with the normal stress it carries at the
      // refraction point (the calibration's I = gamma_dot d / sqrt(sigma_yy /
      // rho)), and with the wall's pressure
      const double sigma_zone = std::isfinite(all.normal_stress) && all.normal_stress > 0. ?
                                  all.normal_stress : p;
      j["I_zone"] = all.max_shear_rate * d / std::sqrt(sigma_zone / pp.density);
      j["I_zone_wall_pressure"] = all.max_shear_rate * d / std::sqrt(p / pp.density);
      j["normal_stress_at_refraction_point_over_p"] = all.normal_stress / p;
      j["zone_crosses_interface"] = all.crosses;
      // the points themselves, in units of R in the frame of fields.csv,
      // with the block standard error of their position along the
      // interface (the centre line's: null unless u changes sign in every
      // block)
      const auto point_over_R = [&](const geometry::Point2 &x) {
        return nlohmann::json::array({x[0] / r_mean, x[1] / r_mean});
      };
      j["refraction_point_over_R"] = point_over_R(all_zone.refraction_point);
      j["refraction_point_over_R_err"] = block_mean(point_s).second;
      if (all_zone.zero_crossing)
        j["centre_line_point_over_R"] = point_over_R(*all_zone.zero_crossing);
      else
        j["centre_line_point_over_R"] = nullptr;
      if (centre_s.size() == point_s.size())
        j["centre_line_point_over_R_err"] = block_mean(centre_s).second;
      else
        j["centre_line_point_over_R_err"] = nullptr;
      const auto put = [&](const std::string &key, const double v_all,
                           const std::vector<double> &v_blocks) {
        j[key] = v_all;
        const auto [m, e] = block_mean(v_blocks);
        j[key + "_block_mean"] = m;
        j[key + "_err"] = e;
      };
      put("phi1_deg", all.phi1, b1);
      put("phi2_deg", all.phi2, b2);
      put("centre_line_phi1_deg", all.centre_phi1, c1);
      put("centre_line_phi2_deg", all.centre_phi2, c2);
      put("zone_friction1", all.zone_friction1, f1);
      put("zone_friction2", all.zone_friction2, f2);
      put("zone_inertial1", all.zone_inertial1, i1);
      put("zone_inertial2", all.zone_inertial2, i2);
      // the halves differ by twice the error of the whole window's mean if
      // the blocks are independent: steady if within 3 of those. With fewer
      // than 4 blocks the halves are the blocks whose scatter gives the
      // error, and the test says nothing (null).
      {
        nlohmann::json h;
        bool steady = true;
        const auto halves = [&](const std::string &key, const double a1,
                                const double a2, const double err) {
          h[key + "_first_half"] = a1;
          h[key + "_second_half"] = a2;
          const double z = std::fabs(a2 - a1) / std::max(2. * err, 1e-12);
          if (cp.blocks >= 4)
            h[key + "_difference_sigmas"] = z;
          else
            h[key + "_difference_sigmas"] = nullptr;
          steady = steady && z < 3.;
        };
        halves("phi1_deg", first_half.phi1, second_half.phi1, block_mean(b1).second);
        halves("phi2_deg", first_half.phi2, second_half.phi2, block_mean(b2).second);
        if (cp.blocks >= 4)
          h["steady"] = steady;
        else
          h["steady"] = nullptr;
        j["halves"] = h;
      }
      // the engine of the steps; a LAMMPS run's steps and speed are
      // LAMMPS's own (its loop time), not this session's
      j["engine"] = prm.run.engine;
      j["processes"] = lammps_times.processes > 0 ? lammps_times.processes : 1u;
      if (lammps_times.processes > 0)
        {
          j["steps"] = lammps_times.steps;
          j["lammps_loop_seconds"] = lammps_times.seconds;
          j["particle_steps_per_second"] =
            lammps_times.seconds > 0. ?
              static_cast<double>(lammps_times.steps) *
                static_cast<double>(engine.particles().size()) /
                lammps_times.seconds :
              0.;
        }
      else
        j["lammps_loop_seconds"] = nullptr;
      j["interface_angle_deg"] = cp.interface_angle;
      j["interface_offset_over_R"] = cp.interface_offset;
      j["frictions"] = prm.contact.law.friction;
      j["wall_roughness"] = cp.wall_roughness;
      j["preparation"] = cp.preparation;
      out->write_summary(*loop, j);
      draw_with_script("plot_cylinder.py", dir);
      out->commit();
      std::cout << "dem: phi1 = " << all.phi1 << " +- " << block_mean(b1).second
                << " deg, phi2 = " << all.phi2 << " +- " << block_mean(b2).second
                << " deg (centre line " << all.centre_phi1 << ", "
                << all.centre_phi2 << "), I_zone = " << j["I_zone"].get<double>()
                << ", " << elapsed() << " s; output in "
                << output_directory_name(prm.output.directory)
                << std::endl;
    }
  } // namespace

  void run_split_cylinder(const DemParameters &prm, const std::string &complete)
  {
    SplitCylinderRun(prm, complete).run();
  }

  void import_lammps_cylinder(const std::string &deck_dir,
                              const std::vector<std::string> &overrides)
  {
    namespace fs = std::filesystem;
    const std::string deck = fs::absolute(deck_dir).lexically_normal().string();
    read_cylinder_deck(deck);
    std::string complete;
    const DemParameters prm =
      read_parameters(deck + "/shearzone.prm", false, &complete, overrides);
    if (prm.box.walls != "split cylinder")
      throw InputError("The deck's parameters '" + deck + "/shearzone.prm' "
                       "are not a split cylinder's. Fix: name a deck that "
                       "`Run/Engine = lammps` wrote.");
    // the staged output replaces its directory: the deck must lie outside
    const fs::path out_dir = fs::weakly_canonical(
      fs::absolute(output_directory_name(prm.output.directory)));
    const fs::path deck_path = fs::weakly_canonical(deck);
    for (fs::path a = deck_path; !a.empty() && a != a.root_path();
         a = a.parent_path())
      if (a == out_dir)
        throw InputError("'Output/Directory' (" + out_dir.string() +
                         ") holds the deck '" + deck + "', which the "
                         "analysis would move aside. Fix: --set "
                         "Output/Directory=ANOTHER_DIRECTORY.");
    SplitCylinderRun run(prm, complete);
    run.run_imported(deck);
  }
} // namespace shearzone::particles
