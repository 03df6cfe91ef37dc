// A run of Rheology/Model = nonlocal: the nonlocal solver (nonlocal.h)
// driven through the cycle loop of driver.h, measured like the local
// model's solution (field.h), with the zone widths at the stations of its
// centre line (geometry/zone_width.h) and the same output directory.
#include <deal.II/base/timer.h>

#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <shearzone/continuum/driver.h>
#include <shearzone/continuum/nonlocal.h>
#include <shearzone/continuum/output.h>
#include <shearzone/continuum/run.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace shearzone::continuum
{
  using namespace dealii;
  using nlohmann::json;

  namespace
  {
    /// |grad w| of the velocity (units of V / R).
    class VelocityShearRate : public DataPostprocessorScalar<2>
    {
    public:
      VelocityShearRate()
        : DataPostprocessorScalar<2>("shear_rate", update_gradients)
      {}
      void evaluate_scalar_field(const DataPostprocessorInputs::Scalar<2> &in,
                                 std::vector<Vector<double>> &out) const override
      {
        for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
          out[q](0) = in.solution_gradients[q].norm();
      }
    };

    /// VTU pieces and a PVTU record on the disk of radius 1: w (units of
    /// V), its shear rate (V/R), psi (p R), g (V/R), material, level, rank.
    void write_nonlocal_fields(const NonlocalSolver &s, const std::string &dir)
    {
      const auto &tria = s.triangulation();
      Vector<float> material(tria.n_active_cells()), level(material),
        rank(material);
      const float me = tria.locally_owned_subdomain();
      for (const auto &cell : tria.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            const auto i = cell->active_cell_index();
            material(i) = cell->material_id();
            level(i) = cell->level();
            rank(i) = me;
          }
      VelocityShearRate shear_rate;
      DataOut<2> out;
      out.attach_triangulation(tria);
      const ScalarField w = s.velocity_field();
      out.add_data_vector(w.dofs, w.values, "w");
      out.add_data_vector(w.dofs, w.values, shear_rate);
      out.add_data_vector(s.dof_handler(), s.solution(),
                          std::vector<std::string>{"psi", "g"});
      out.add_data_vector(material, "material");
      out.add_data_vector(level, "level");
      out.add_data_vector(rank, "mpi_rank");
      out.build_patches(s.mapping(), s.dof_handler().get_fe().degree);
      DataOutBase::VtkFlags flags;
      flags.compression_level = DataOutBase::VtkFlags::best_speed;
      out.set_flags(flags);
      out.write_vtu_with_pvtu_record(dir + "/", "solution", 0,
                                     tria.get_communicator(), 2, 0);
    }

  } // namespace

  json run_nonlocal_scene(const RunParameters &p,
                          const ParameterHandler &prm,
                          MPI_Comm comm,
                          const bool write_output,
                          const ExtraOutput &extra)
  {
    Timer timer(comm, true);
    const double R = p.geometry.radius, V = p.loading.wall_speed,
                 P = p.loading.pressure;
    const double alpha = p.geometry.interface_angle_deg * M_PI / 180.;
    const geometry::SplitCylinder disk(R, alpha, p.geometry.interface_offset),
      unit(1., alpha, p.geometry.interface_offset / R);
    const double mu1 = p.material[0].law.static_friction(),
                 mu2 = p.material[1].law.static_friction();
    const geometry::ExactPath exact = geometry::exact_path(disk, mu1, mu2),
                              exact_unit = geometry::exact_path(unit, mu1, mu2);

    std::array<NonlocalMaterial, 2> mats;
    std::array<double, 2> d_over_R{};
    for (unsigned int m = 0; m < 2; ++m)
      {
        const MaterialParameters &mp = p.material[m];
        mats[m].law = mp.law;
        d_over_R[m] = mp.grain_diameter / R;
        mats[m].length = mp.nonlocal_amplitude * d_over_R[m];
        mats[m].kappa =
          d_over_R[m] * std::sqrt(mp.grain_density / P) * V;
      }
    NonlocalRegularisation reg;
    reg.fluidity_floor = p.nonlocal.fluidity_floor;
    reg.stress = p.nonlocal.stress_regularisation;
    reg.friction = p.nonlocal.friction_smoothing;

    // The solver is destroyed inside the handler of a failure, as the
    // local model's is (run.cc).
    auto owned = std::make_unique<NonlocalSolver>(
      unit, mats, reg, p.refinement.polynomial_degree, comm);
    NonlocalSolver &s = *owned;
    s.verbosity = p.output.verbosity >= 2 ? 1 : 0;
    s.continuation_cell_size = p.nonlocal.continuation_cell_size;
    s.continuation_max_level = p.nonlocal.continuation_max_level;
    s.iterative_linear_solver = p.nonlocal.linear_solver == "gmres-amg";
    const double first_factor =
      std::max(p.nonlocal.initial_length /
                 std::max(mats[0].length, mats[1].length),
               1.);
    const double first_rate =
      std::max(p.nonlocal.initial_rate_scale /
                 std::max(mats[0].kappa, mats[1].kappa),
               1.);
    // The nonlocal zone has a finite width: its centre line converges at
    // the elements' order, and a first-order extrapolation in the cell
    // size would overshoot; the last mesh's centre line is reported.
    const std::string kind =
      p.refinement.refraction_point_estimate == "largest shear rate" ?
        "largest shear rate" :
        "centre line";
    s.pcout << "shearzone run: nonlocal model, alpha = "
            << p.geometry.interface_angle_deg
            << " deg, offset = " << p.geometry.interface_offset
            << ", mu_s = " << mu1 << " / " << mu2 << ", A d / R = "
            << mats[0].length << " / " << mats[1].length
            << ", kappa = " << mats[0].kappa << " / " << mats[1].kappa
            << " (continuations from " << first_factor << " and "
            << first_rate << " times), "
            << Utilities::MPI::n_mpi_processes(comm) << " process(es)"
            << std::endl;

    const unsigned int initial_level = p.refinement.initial_refinements;
    const CycleSteps steps{
      s.pcout,
      comm,
      [&]() {
        s.make_mesh(p.refinement.coarse_cell_size, initial_level);
        s.setup_system(false, 1.);
      },
      [&](const unsigned int cycle) {
        // one level more per cycle than the finest the continuation
        // reached (the initial mesh's without the adaptive continuation)
        const unsigned int base = std::max(initial_level, s.continuation_level());
        if (p.refinement.uniform)
          s.adapt_mesh(1., 0., base + cycle);
        else
          s.adapt_mesh(p.nonlocal.refine_fraction, p.nonlocal.coarsen_fraction,
                       base + cycle);
      },
      [&]() { return s.n_active_cells(); },
      [&]() { return s.n_dofs(); },
      [&](const bool initial) -> unsigned int {
        if (!initial)
          return s.solve_newton(p.nonlocal.tolerance).iterations;
        s.set_amplitude_factor(first_factor);
        s.set_rate_factor(first_rate);
        s.initialise();
        unsigned int n = 0;
        if (p.nonlocal.continuation_cell_size > 0.)
          {
            // the adaptive continuation: the rate first, at the large
            // amplitude on the coarse mesh (g smooth, the mesh cheap),
            // then the amplitude in the scene's flow, the mesh following
            // the narrowing zone
            if (first_rate > 1.)
              n += s.solve_rate_continuation(first_rate,
                                             p.nonlocal.amplitude_reduction,
                                             p.nonlocal.tolerance);
            n += s.solve_continuation(first_factor, p.nonlocal.amplitude_reduction,
                                      p.nonlocal.tolerance);
            return n;
          }
        n += s.solve_continuation(first_factor, p.nonlocal.amplitude_reduction,
                                  p.nonlocal.tolerance);
        if (first_rate > 1.)
          n += s.solve_rate_continuation(first_rate,
                                         p.nonlocal.amplitude_reduction,
                                         p.nonlocal.tolerance);
        return n;
      },
      [&](CycleRecord &rec, const CycleRecord *previous) {
        s.compute_velocity();
        const ScalarField w = s.velocity_field();
        rec.cells = s.n_active_cells();
        rec.dofs = s.n_dofs();
        rec.min_cell_size = s.min_cell_size() * R;
        rec.dissipation = s.dissipation() * P * V * R;
        rec.l1_error = l1_error(w, exact_unit, 1.);
        // measured on the unit disk, reported in the scene's units
        ZoneMeasurement z = measure_zone(w, 1.);
        const auto scaled = [R](const geometry::Point2 &x) {
          return geometry::Point2{{R * x[0], R * x[1]}};
        };
        z.refraction_point = scaled(z.refraction_point);
        if (z.zero_crossing)
          z.zero_crossing = scaled(*z.zero_crossing);
        z.max_shear_rate *= V / R;
        z.crossing_cell_size *= R;
        rec.zone = z;
        estimate_refraction(rec, previous, disk, kind);
      }};

    std::vector<CycleRecord> cycles;
    try
      {
        try
          {
            cycles = run_cycles(steps, p.refinement);
          }
        catch (const NumericalFailure &e)
          {
            // the usual cause: a cooperative length the mesh does not
            // resolve
            std::ostringstream m;
            m << e.what() << " The cooperative lengths A d / R = "
              << mats[0].length << " / " << mats[1].length;
            if (p.nonlocal.continuation_cell_size > 0.)
              m << " with the adaptive continuation (cells of at most "
                << p.nonlocal.continuation_cell_size
                << " A d where g matters, finest level "
                << s.continuation_level() << " of at most "
                << p.nonlocal.continuation_max_level
                << "). Fix: a smaller Nonlocal model/Continuation cell size "
                   "or a higher Continuation maximum level, or a smaller "
                   "Amplitude reduction.";
            else
              m << " against the initial mesh's cells of about "
                << p.refinement.coarse_cell_size /
                     std::pow(2., p.refinement.initial_refinements)
                << " R. Fix: the adaptive continuation (Nonlocal "
                   "model/Continuation cell size = 2), or refine the initial "
                   "mesh (Mesh refinement/Initial refinements or Coarse cell "
                   "size) to cells of at most about 3 A d / R, or a larger "
                   "Nonlocal model/Initial length, or a smaller Amplitude "
                   "reduction.";
            throw NumericalFailure(m.str());
          }
      }
    catch (...)
      {
        owned.reset();
        throw;
      }
    const double seconds = timer.wall_time();
    json summary = make_summary(p, disk, exact, cycles, seconds,
                                Utilities::MPI::n_mpi_processes(comm));
    summary["refraction_point_estimate"] = kind;
    const CycleRecord &last = cycles.back();
    summary["zone_width_over_d"] =
      last.zone.zero_crossing ?
        zone_widths_over_d(s.velocity_field(),
                           {{(*last.zone.zero_crossing)[0] / R,
                             (*last.zone.zero_crossing)[1] / R}},
                           p.output.stations, d_over_R) :
        json(nullptr);
    summary["nonlocal"] = {
      {"amplitude",
       {p.material[0].nonlocal_amplitude, p.material[1].nonlocal_amplitude}},
      {"length_over_R", {mats[0].length, mats[1].length}},
      {"grain_diameter_over_R", {d_over_R[0], d_over_R[1]}},
      {"inertial_number_scale", {mats[0].kappa, mats[1].kappa}},
      {"continuation_first_factor", first_factor},
      {"continuation_cell_size", p.nonlocal.continuation_cell_size},
      {"continuation_finest_level", s.continuation_level()},
      {"rate_continuation_first_factor", first_rate},
      {"fluidity_floor", reg.fluidity_floor},
      {"stress_regularisation", reg.stress},
      {"friction_smoothing", reg.friction},
      {"linear_solver", p.nonlocal.linear_solver},
      {"linear_iterations", s.linear_iterations}};

    std::unique_ptr<StagedDirectory> staged;
    if (write_output)
      {
        const OutputParameters &out = p.output;
        staged = write_run_directory(
          out, prm, comm, summary,
          [&](const std::string &dir) {
            if (out.write_fields)
              write_nonlocal_fields(s, dir);
            if (out.write_image)
              write_cell_table(s.velocity_field(), dir, R, V / R);
            write_grid_reporting(s.velocity_field(), 1., out, dir, s.pcout);
          },
          extra, s.pcout);
      }
    print_result(summary, true, s.pcout);
    return summary;
  }
} // namespace shearzone::continuum
