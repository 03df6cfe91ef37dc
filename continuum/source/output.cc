#include <deal.II/base/mpi.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <shearzone/common/csv.h>
#include <shearzone/continuum/output.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace shearzone::continuum
{
  using namespace dealii;
  namespace fs = std::filesystem;

  namespace
  {
    class ShearRate : public DataPostprocessorScalar<2>
    {
    public:
      ShearRate()
        : DataPostprocessorScalar<2>("shear_rate", update_gradients)
      {}
      void evaluate_scalar_field(
        const DataPostprocessorInputs::Scalar<2> &in,
        std::vector<Vector<double>> &out) const override
      {
        for (unsigned int q = 0; q < in.solution_gradients.size(); ++q)
          out[q](0) = in.solution_gradients[q].norm();
      }
    };
  } // namespace

  void write_fields(const AntiplaneSolver &solver, const std::string &dir)
  {
    const auto &tria = solver.triangulation();
    Vector<float> material(tria.n_active_cells()), friction(material),
      level(material), rank(material);
    const float me = tria.locally_owned_subdomain();
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const auto i = cell->active_cell_index();
          material(i) = cell->material_id();
          friction(i) = solver.potential(cell->material_id() == 2 ? 2 : 1)
                          .friction_law()
                          .static_friction();
          level(i) = cell->level();
          rank(i) = me;
        }
    ShearRate shear_rate;
    DataOut<2> out;
    out.attach_dof_handler(solver.dof_handler());
    out.add_data_vector(solver.solution(), "u");
    out.add_data_vector(solver.solution(), shear_rate);
    out.add_data_vector(material, "material");
    out.add_data_vector(friction, "static_friction");
    out.add_data_vector(level, "level");
    out.add_data_vector(rank, "mpi_rank");
    out.build_patches(solver.mapping(),
                      solver.dof_handler().get_fe().degree);
    // zlib's fastest level: deal.II's default (best_compression) took
    // most of the fields' 0.25 s on the default scene for files only
    // somewhat smaller
    DataOutBase::VtkFlags flags;
    flags.compression_level = DataOutBase::VtkFlags::best_speed;
    out.set_flags(flags);
    out.write_vtu_with_pvtu_record(dir + "/", "solution", 0,
                                   tria.get_communicator(), 2, 0);
  }

  void write_cell_table(const AntiplaneSolver &solver, const std::string &dir)
  {
    const auto &dofs = solver.dof_handler();
    const QMidpoint<2> centre;
    FEValues<2> fev(solver.mapping(), dofs.get_fe(), centre, update_gradients);
    std::vector<Tensor<1, 2>> g(1);
    std::vector<double> local;
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fev.reinit(cell);
          fev.get_function_gradients(solver.solution(), g);
          // vertices in counter-clockwise order for a polygon
          for (const unsigned int v : {0u, 1u, 3u, 2u})
            {
              local.push_back(cell->vertex(v)[0]);
              local.push_back(cell->vertex(v)[1]);
            }
          local.push_back(g[0].norm());
          local.push_back(cell->material_id());
        }
    MPI_Comm comm = solver.triangulation().get_communicator();
    const auto parts = Utilities::MPI::gather(comm, local, 0);
    if (Utilities::MPI::this_mpi_process(comm) != 0)
      return;
    CsvWriter csv({"x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3", "shear_rate",
                   "material"});
    for (const auto &part : parts)
      for (std::size_t i = 0; i + 9 < part.size(); i += 10)
        {
          std::vector<CsvCell> row(part.begin() + i, part.begin() + i + 9);
          row.push_back(static_cast<long long>(part[i + 9]));
          csv.add_row(row);
        }
    csv.write(dir + "/cells.csv");
  }

  bool draw_shear_rate_image(const std::string &dir)
  {
    return draw_with_script("plot_shear_rate.py", dir);
  }
} // namespace shearzone::continuum
