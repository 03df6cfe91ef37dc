#include <deal.II/base/timer.h>

#include <shearzone/continuum/output.h>
#include <shearzone/continuum/run.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace shearzone::continuum
{
  using namespace dealii;
  using nlohmann::json;

  namespace
  {
    double deg(const double rad)
    {
      return rad * 180. / M_PI;
    }

    json point(const geometry::Point2 &p)
    {
      return json::array({p[0], p[1]});
    }

    /// PREFIXphi1_deg, PREFIXphi2_deg and @p point_key of an estimate,
    /// null where it is empty.
    void write_estimate(json &j,
                        const std::string &prefix,
                        const std::string &point_key,
                        const std::optional<RefractionEstimate> &e)
    {
      j[prefix + "phi1_deg"] = e ? json(deg(e->phi1)) : json(nullptr);
      j[prefix + "phi2_deg"] = e ? json(deg(e->phi2)) : json(nullptr);
      j[point_key] = e ? point(e->point) : json(nullptr);
    }

    /// The measured zone of a cycle. phi1_deg, phi2_deg, refraction_point
    /// and sin_ratio are the reported estimate (Refraction point
    /// estimate); the largest_shear_rate_, centre_line_ (with
    /// zero_crossing) and extrapolated_ keys are the three estimates
    /// themselves. Where u does not change sign along the interface the
    /// zone does not cross it, and they are null.
    json zone_json(const CycleRecord &c)
    {
      json j;
      const ZoneMeasurement &z = c.zone;
      j["zone_crosses_interface"] = c.reported.has_value();
      write_estimate(j, "", "refraction_point", c.reported);
      j["sin_ratio"] = c.reported ? json(std::sin(c.reported->phi1) /
                                         std::sin(c.reported->phi2)) :
                                    json(nullptr);
      write_estimate(j, "largest_shear_rate_", "largest_shear_rate_point",
                     z.largest_shear_rate());
      j["max_shear_rate"] = z.max_shear_rate;
      write_estimate(j, "centre_line_", "zero_crossing", z.centre_line());
      write_estimate(j, "extrapolated_", "extrapolated_point", c.extrapolated);
      return j;
    }

    /// The estimated uncertainty of the angles (degrees), null if unknown.
    json uncertainty_json(const CycleRecord &c)
    {
      return std::isfinite(c.angle_uncertainty) ?
               json(deg(c.angle_uncertainty)) :
               json(nullptr);
    }

    /// Errors of a cycle's measurement against the exact reference: the
    /// reported estimate (phi1_deg, phi2_deg, refraction_point_over_R) and
    /// each of the three estimates.
    json errors_json(const CycleRecord &c,
                     const geometry::ExactPath &exact,
                     const double exact_dissipation,
                     const double R)
    {
      json err;
      if (exact.kind == geometry::ExactPath::Kind::crossing && c.reported)
        {
          const auto add = [&](const std::string &prefix,
                               const std::string &point_key,
                               const std::optional<RefractionEstimate> &e) {
            if (!e)
              return;
            err[prefix + "phi1_deg"] = deg(e->phi1 - *exact.phi1);
            err[prefix + "phi2_deg"] = deg(e->phi2 - *exact.phi2);
            err[point_key] =
              geometry::distance(e->point, *exact.refraction_point) / R;
          };
          add("", "refraction_point_over_R", c.reported);
          add("largest_shear_rate_", "largest_shear_rate_point_over_R",
              c.zone.largest_shear_rate());
          add("centre_line_", "zero_crossing_over_R", c.zone.centre_line());
          add("extrapolated_", "extrapolated_point_over_R", c.extrapolated);
        }
      err["dissipation_relative"] =
        (c.dissipation - exact_dissipation) / exact_dissipation;
      err["u_l1"] = c.l1_error;
      return err;
    }
  } // namespace

  std::string errors_key(const bool quasi_static)
  {
    return quasi_static ? "errors" : "deviation_from_quasi_static_limit";
  }

  json make_summary(const AntiplaneSolver &solver,
                    const std::vector<CycleRecord> &cycles,
                    const double wall_seconds)
  {
    return make_summary(solver.parameters(), solver.geometry(),
                        solver.exact_reference(), cycles, wall_seconds,
                        Utilities::MPI::n_mpi_processes(
                          solver.triangulation().get_communicator()));
  }

  json make_summary(const RunParameters &p,
                    const geometry::SplitCylinder &g,
                    const geometry::ExactPath &exact,
                    const std::vector<CycleRecord> &cycles,
                    const double wall_seconds,
                    const unsigned int processes)
  {
    const double mu1 = p.material[0].law.static_friction(),
                 mu2 = p.material[1].law.static_friction();
    const CycleRecord &last = cycles.back();
    const double R = g.radius();

    json j = zone_json(last);
    j["refraction_point_estimate"] = p.refinement.refraction_point_estimate;
    j["angle_uncertainty_deg"] = uncertainty_json(last);
    j["dissipation"] = last.dissipation;
    j["cells"] = last.cells;
    j["dofs"] = last.dofs;
    j["wall_seconds"] = wall_seconds;
    j["min_cell_size"] = last.min_cell_size;
    j["newton_iterations"] = 0;
    for (const auto &c : cycles)
      j["newton_iterations"] = j["newton_iterations"].get<unsigned int>() +
                               c.newton_iterations;
    j["processes"] = processes;
    j["revision"] = revision();
    j["rheology"] = p.loading.model_name();
    j["scene"] = {{"radius", R},
                  {"interface_angle_deg", p.geometry.interface_angle_deg},
                  {"interface_offset", p.geometry.interface_offset},
                  {"static_friction", {mu1, mu2}},
                  {"pressure", p.loading.pressure},
                  {"wall_speed", p.loading.wall_speed}};

    // The exact zero-width reference uses the static frictions; it is the
    // limit of the quasi-static problem.
    json e;
    e["path"] = exact.kind_name();
    json vertices = json::array();
    for (const auto &v : exact.vertices)
      vertices.push_back(point(v));
    e["vertices"] = vertices;
    e["phi1_deg"] = exact.phi1 ? json(deg(*exact.phi1)) : json(nullptr);
    e["phi2_deg"] = exact.phi2 ? json(deg(*exact.phi2)) : json(nullptr);
    e["refraction_point"] =
      exact.refraction_point ? point(*exact.refraction_point) : json(nullptr);
    e["exit_point"] = exact.exit_point ? point(*exact.exit_point) : json(nullptr);
    e["dissipation"] = p.loading.pressure * p.loading.wall_speed * exact.cost;
    e["snell_ratio"] = mu2 / mu1;
    j["exact"] = e;

    const double exact_dissipation = e["dissipation"].get<double>();
    // With the rate-dependent law the zero-width reference is only the
    // quasi-static limit: the differences are physics, not errors.
    const std::string key = errors_key(p.loading.quasi_static);
    j[key] = errors_json(last, exact, exact_dissipation, R);

    json cyc = json::array();
    for (const auto &c : cycles)
      {
        json r = zone_json(c);
        r["cycle"] = c.cycle;
        r["cells"] = c.cells;
        r["dofs"] = c.dofs;
        r["newton_iterations"] = c.newton_iterations;
        r["min_cell_size"] = c.min_cell_size;
        r["crossing_cell_size"] =
          std::isfinite(c.zone.crossing_cell_size) ?
            json(c.zone.crossing_cell_size) :
            json(nullptr);
        r["dissipation"] = c.dissipation;
        r["wall_seconds"] = c.wall_seconds;
        r["angle_uncertainty_deg"] = uncertainty_json(c);
        r[key] = errors_json(c, exact, exact_dissipation, R);
        cyc.push_back(r);
      }
    j["cycles"] = cyc;
    return j;
  }

  std::unique_ptr<StagedDirectory>
  write_run_directory(const OutputParameters &out,
                           const ParameterHandler &prm,
                           MPI_Comm comm,
                           const json &summary,
                           const std::function<void(const std::string &)> &fields,
                           const ExtraOutput &extra,
                           const ConditionalOStream &pcout)
  {
    auto staged = std::make_unique<StagedDirectory>(out.directory, comm);
    StagedDirectory &dir = *staged;
    {
      // collective writes: agree on success before going on
      std::string local_error;
      try
        {
          fields(dir.path());
        }
      catch (const std::exception &e)
        {
          local_error = e.what();
        }
      if (Utilities::MPI::max(local_error.empty() ? 0 : 1, comm) > 0)
        throw OutputError("writing the fields, the cell table or the grid "
                          "failed" +
                          (local_error.empty() ? std::string() :
                                                 ": " + local_error));
    }
    // The first process writes the small files; an error there is
    // broadcast so that every process stops with it (no process may be
    // left waiting in commit()).
    std::string error;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        try
          {
            std::ostringstream prm_text;
            prm_text << "# Complete parameters of this run; shearzone "
                     << revision() << "\n";
            prm.print_parameters(prm_text, ParameterHandler::PRM);
            write_file_atomically(dir.path() + "/parameters.prm",
                                  prm_text.str());
            write_file_atomically(dir.path() + "/revision.txt",
                                  revision() + "\n");
            write_file_atomically(dir.path() + "/summary.json",
                                  summary.dump(2) + "\n");
            if (out.write_image)
              draw_shear_rate_image(dir.path());
            if (extra)
              extra(dir.path(), summary);
          }
        catch (const std::exception &e)
          {
            error = e.what();
          }
      }
    error = Utilities::MPI::broadcast(comm, error, 0);
    if (!error.empty())
      throw OutputError(error);
    dir.commit();
    pcout << "wrote " << out.directory << "/" << std::endl;
    return staged;
  }

  void write_grid_reporting(const ScalarField &u,
                            const double wall_speed,
                            const OutputParameters &out,
                            const std::string &dir,
                            const ConditionalOStream &pcout)
  {
    if (out.sample_grid_points == 0)
      return;
    Timer grid_timer;
    const std::size_t valid =
      write_grid_table(u, wall_speed, out.sample_grid_points, dir);
    grid_timer.stop();
    if (out.verbosity >= 1)
      {
        std::ostringstream line;
        line << "grid.csv: " << out.sample_grid_points << " x "
             << out.sample_grid_points << " points, " << valid
             << " in the domain, sampled and written in "
             << std::setprecision(2) << grid_timer.wall_time() << " s";
        pcout << line.str() << std::endl;
      }
  }

  void print_result(const json &summary,
                    const bool rate_dependent,
                    const ConditionalOStream &pcout)
  {
    if (summary["zone_crosses_interface"].get<bool>())
      pcout << std::fixed << std::setprecision(3)
            << "phi1 = " << summary["phi1_deg"].get<double>()
            << " deg, phi2 = " << summary["phi2_deg"].get<double>()
            << " deg, sin(phi1)/sin(phi2) = "
            << summary["sin_ratio"].get<double>() << " ("
            << summary["refraction_point_estimate"].get<std::string>()
            << "; largest shear rate on the last mesh: "
            << summary["largest_shear_rate_phi1_deg"].get<double>() << " / "
            << summary["largest_shear_rate_phi2_deg"].get<double>() << " deg)"
            << std::endl;
    else
      pcout << "the zone does not cross the interface" << std::endl;
    if (summary["exact"]["phi1_deg"].is_number())
      pcout << std::fixed << std::setprecision(3)
            << "exact: phi1 = " << summary["exact"]["phi1_deg"].get<double>()
            << " deg, phi2 = " << summary["exact"]["phi2_deg"].get<double>()
            << " deg (path: " << summary["exact"]["path"].get<std::string>()
            << ")" << std::endl;
    else
      pcout << "exact: the straight cut (path: straight)" << std::endl;
    if (summary["exact"]["path"] == "along_interface")
      pcout << "  (the exact zone runs along the interface: its phi1 is "
               "taken at the entry point, its phi2 at the exit point, and "
               "the measured angles from one point are not comparable with "
               "them; compare the dissipation)"
            << std::endl;
    if (rate_dependent)
      pcout << "  (exact: the quasi-static limit, mu = mu_s; the "
               "rate-dependent solution differs from it by physics)"
            << std::endl;
    pcout << std::scientific << std::setprecision(6)
          << "dissipation = " << summary["dissipation"].get<double>()
          << " W/m, exact " << summary["exact"]["dissipation"].get<double>()
          << std::endl
          << std::fixed;
    pcout << "wall time " << std::setprecision(2)
          << summary["wall_seconds"].get<double>() << " s" << std::defaultfloat
          << std::endl;
  }

  json run_scene(const std::string &file_or_text,
                 MPI_Comm comm,
                 const bool is_text,
                 const bool write_output,
                 const ExtraOutput &extra,
                 const std::vector<std::string> &overrides)
  {
    Timer timer(comm, true);
    ParameterHandler prm;
    RunParameters params;
    read_parameters(file_or_text, prm, params, is_text, overrides);
    if (params.loading.nonlocal)
      return run_nonlocal_scene(params, prm, comm, write_output, extra);

    // The solver is destroyed inside the handler of a failure, not while
    // the exception unwinds: its TimerOutput would otherwise warn about an
    // uncaught exception before the failure's own message.
    auto owned_solver = std::make_unique<AntiplaneSolver>(params, comm);
    AntiplaneSolver &solver = *owned_solver;
    solver.pcout << "shearzone run: alpha = "
                 << params.geometry.interface_angle_deg
                 << " deg, offset = " << params.geometry.interface_offset
                 << ", mu_s = " << params.material[0].law.static_friction()
                 << " / " << params.material[1].law.static_friction() << ", "
                 << Utilities::MPI::n_mpi_processes(comm) << " process(es)"
                 << std::endl;
    std::vector<CycleRecord> cycles;
    try
      {
        cycles = solver.run();
      }
    catch (...)
      {
        owned_solver.reset();
        throw;
      }
    const double seconds = timer.wall_time();
    json summary = make_summary(solver, cycles, seconds);
    const CycleRecord &last = cycles.back();
    summary["zone_width_over_d"] =
      last.zone.zero_crossing ?
        zone_widths_over_d(solver.velocity_field(), *last.zone.zero_crossing,
                           params.output.stations,
                           {params.material[0].grain_diameter,
                            params.material[1].grain_diameter},
                           params.loading.wall_speed) :
        json(nullptr);

    // kept to the end, so that its log.txt has the closing lines as well
    std::unique_ptr<StagedDirectory> staged;
    if (write_output)
      {
        const OutputParameters &out = params.output;
        staged = write_run_directory(
          out, prm, comm, summary,
          [&](const std::string &dir) {
            if (out.write_fields)
              write_fields(solver, dir);
            if (out.write_image)
              write_cell_table(solver.velocity_field(), dir);
            write_grid_reporting(solver.velocity_field(),
                                 params.loading.wall_speed, out, dir,
                                 solver.pcout);
          },
          extra, solver.pcout);
      }
    print_result(summary, !params.loading.quasi_static, solver.pcout);
    return summary;
  }

  std::string parameter_documentation()
  {
    return parameter_listing(&RunParameters::declare);
  }

  int run_command(const ParameterFileInput &input, MPI_Comm comm)
  {
    return run_reporting_errors("run", input, comm);
  }

  int run_reporting_errors(const std::string &command,
                           const ParameterFileInput &input,
                           MPI_Comm comm,
                           const ExtraOutput &extra)
  {
    return report_errors(command, comm, [&]() {
      run_scene(input.file, comm, false, true, extra, input.overrides);
      return static_cast<int>(success);
    });
  }
} // namespace shearzone::continuum
