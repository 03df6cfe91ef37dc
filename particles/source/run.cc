#include <shearzone/common/csv.h>
#include <shearzone/common/files.h>
#include <shearzone/common/parameters.h>
#include <shearzone/common/command.h>
#include <shearzone/particles/cylinder.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/run_loop.h>
#include <shearzone/particles/scene.h>

#include <nlohmann/json.hpp>
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace shearzone::particles
{
  namespace fs = std::filesystem;

  namespace
  {
    const std::string series_header = CsvWriter::header(
      {"time", "strain", "step", "sigma_xx", "sigma_yy", "sigma_zz",
       "sigma_xy", "sigma_xz", "sigma_yz", "pressure", "shear_stress",
       "mu_eff", "kinetic_energy", "fluctuating_kinetic_energy",
       "rotational_energy", "elastic_energy", "coordination",
       "volume_fraction", "L_y", "wall_bottom_fx", "wall_bottom_fy",
       "wall_top_fx", "wall_top_fy"});

    /// One row of timeseries.csv (stress compression positive; shear
    /// stress -sigma_xy, positive for a positive shear rate).
    std::string series_row(const Engine &e)
    {
      const Measurement m = e.measure();
      std::array<double, 9> s;
      for (int k = 0; k < 9; ++k)
        s[k] = m.stress_contact[k] + m.stress_kinetic[k];
      std::vector<CsvCell> row = {m.time,
                                  e.strain(),
                                  static_cast<long long>(m.step),
                                  s[0],
                                  s[4],
                                  s[8],
                                  s[1],
                                  s[2],
                                  s[5],
                                  (s[0] + s[4] + s[8]) / 3.,
                                  -s[1],
                                  s[4] != 0. ? -s[1] / s[4] : 0.,
                                  m.kinetic_energy,
                                  m.fluctuating_kinetic_energy,
                                  m.rotational_energy,
                                  m.elastic_energy,
                                  m.coordination,
                                  m.volume_fraction,
                                  e.box().length.y};
      const auto &w = e.walls();
      for (std::size_t g = 0; g < 2; ++g)
        row.insert(row.end(), {g < w.size() ? w[g].force.x : 0.,
                               g < w.size() ? w[g].force.y : 0.});
      return CsvWriter::line(row);
    }
  } // namespace

  std::string format_seconds(const double s)
  {
    std::ostringstream o;
    if (s < 120.)
      o << std::fixed << std::setprecision(0) << s << " s";
    else if (s < 7200.)
      o << std::fixed << std::setprecision(1) << s / 60. << " min";
    else
      o << std::fixed << std::setprecision(1) << s / 3600. << " h";
    return o.str();
  }

  void run_dem(const std::string &file_or_text, const bool is_text,
               const std::vector<std::string> &overrides)
  {
    std::string complete;
    const DemParameters prm =
      read_parameters(file_or_text, is_text, &complete, overrides);
    scene_type(prm.box.walls).run(prm, complete);
  }

  void run_box(const DemParameters &prm, const std::string &complete)
  {
    if (prm.run.threads > 0)
      omp_set_num_threads(prm.run.threads);
    Engine engine = make_set_up_engine(prm);
    const std::uint64_t hash = prm.physics_hash();
    std::string series = series_header;
    std::vector<SnapshotRecord> snapshots;
    if (!prm.output.restart_file.empty())
      {
        series = RunLoop::restore(engine, prm.output.restart_file, hash);
        std::cout << "dem: restarted from '" << prm.output.restart_file
                  << "' at t = " << engine.time() << " s, step "
                  << engine.steps() << std::endl;
      }
    // a restart keeps the snapshots before the checkpoint: those of the
    // interrupted run's DIR.partial, or, if it finished (at an earlier
    // End time), those of DIR, copied
    const bool restarted = !prm.output.restart_file.empty();
    const std::string final_dir = output_directory_name(prm.output.directory);
    RunOutput out(prm.output, restarted);
    const std::string dir = out.path();
    if (restarted)
      {
        std::vector<SnapshotRecord> earlier =
          earlier_snapshots(dir, engine.steps());
        if (earlier.empty())
          {
            earlier = earlier_snapshots(final_dir, engine.steps(), false);
            for (const auto &s : earlier)
              fs::copy_file(final_dir + "/" + s.file, dir + "/" + s.file,
                            fs::copy_options::overwrite_existing);
          }
        snapshots = earlier;
      }
    out.write_parameters(complete);
    // the series so far, then each row as it is sampled
    SeriesFile series_file;
    series_file.open(dir + "/timeseries.csv", series);
    const auto sample = [&]() {
      const std::string row = series_row(engine);
      series += row;
      series_file.append(row);
    };
    const double dt = engine.parameters().time_step;
    const std::uint64_t last_step = static_cast<std::uint64_t>(
      std::llround(prm.run.end_time / dt));
    if (prm.output.lammps_export)
      write_lammps(engine, dir + "/lammps",
                   last_step > engine.steps() ? last_step - engine.steps() :
                                                0);
    const auto snapshot = [&]() {
      std::ostringstream name;
      name << "snapshot_" << std::setw(9) << std::setfill('0')
           << engine.steps() << ".h5";
      write_snapshot(engine, dir + "/" + name.str());
      snapshots.push_back({name.str(), engine.time(), engine.particles().size()});
      write_xdmf(snapshots, dir + "/snapshots.xdmf");
    };
    snapshot();
    if (engine.steps() == 0)
      sample();
    std::cout << "dem: " << engine.particles().n_free() << " spheres ("
              << engine.particles().size() - engine.particles().n_free()
              << " frozen), time step " << dt << " s (stability limit "
              << engine.largest_stable_time_step() << " s), "
              << last_step << " steps to t = " << prm.run.end_time << " s, "
              << omp_get_max_threads() << " threads" << std::endl;
    RunSchedule schedule;
    schedule.checkpoint_steps =
      static_cast<std::uint64_t>(prm.output.checkpoint_interval);
    schedule.progress_seconds = prm.output.progress_interval;
    // the checkpoint's state is the series so far
    RunLoop loop(engine, schedule, hash, checkpoint_file_name(prm.output),
                 [&]() { return series; },
                 [](const std::string &line) { std::cout << line << std::endl; });
    const std::uint64_t first_step = engine.steps();
    RunPhase run;
    run.finished = [&]() { return engine.steps() >= last_step; };
    // the steps up to the next output in one Engine::run (its steps share
    // their parallel regions), and at most 1000 between progress checks
    run.steps = [&](const std::uint64_t s) {
      return steps_to_next_stop(
        s, last_step, 1000,
        {static_cast<std::uint64_t>(prm.output.sample_interval),
         static_cast<std::uint64_t>(prm.output.snapshot_interval),
         static_cast<std::uint64_t>(prm.output.checkpoint_interval)});
    };
    run.after = [&]() {
      const std::uint64_t s = engine.steps();
      if (s % prm.output.sample_interval == 0)
        sample();
      if (prm.output.snapshot_interval > 0 &&
          s % prm.output.snapshot_interval == 0 && s != last_step)
        snapshot();
      return StepOutcome::go_on;
    };
    run.progress = [&]() {
      const std::uint64_t s = engine.steps();
      const double left = RunLoop::time_to_go(
        static_cast<double>(s) / last_step,
        static_cast<double>(first_step) / last_step, loop.phase_elapsed());
      std::ostringstream o;
      o << "dem: t = " << std::setprecision(4) << engine.time() << " s of "
        << prm.run.end_time << " (" << std::setprecision(3)
        << 100. * s / static_cast<double>(last_step) << "%), strain "
        << engine.strain() << ", step " << s << ", " << std::setprecision(3)
        << loop.particle_steps_per_second() << " particle-steps/s, ETA "
        << format_seconds(left);
      return o.str();
    };
    loop.run(run);
    if (last_step % prm.output.sample_interval != 0)
      sample();
    snapshot();
    series_file.close();
    const Measurement m = engine.measure();
    nlohmann::json j;
    j["spheres"] = engine.particles().size();
    j["free_spheres"] = engine.particles().n_free();
    j["time_step"] = dt;
    j["time"] = engine.time();
    j["strain"] = engine.strain();
    j["threads"] = omp_get_max_threads();
    j["neighbour_list_builds"] = engine.n_builds();
    j["final"]["coordination"] = m.coordination;
    j["final"]["volume_fraction"] = m.volume_fraction;
    j["final"]["kinetic_energy"] = m.kinetic_energy;
    j["final"]["contacts"] = m.n_contacts;
    const double wall = out.write_summary(loop, j).at("wall_seconds");
    out.commit();
    std::cout << "dem: done in " << format_seconds(wall) << ", output in "
              << output_directory_name(prm.output.directory)
              << std::endl;
  }

  std::string parameter_documentation()
  {
    return parameter_listing(&DemParameters::declare);
  }

  int dem_import_command(const std::string &deck_dir,
                         const std::vector<std::string> &overrides)
  {
    return report_errors("dem", MPI_COMM_SELF, [&]() {
      import_lammps_cylinder(deck_dir, overrides);
      return static_cast<int>(success);
    });
  }

  int dem_command(const ParameterFileInput &input)
  {
    return report_errors("dem", MPI_COMM_SELF, [&]() {
      run_dem(input.file, false, input.overrides);
      return static_cast<int>(success);
    });
  }
} // namespace shearzone::particles
