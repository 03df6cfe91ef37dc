#include <deal.II/base/mpi.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <shearzone/continuum/output.h>
#include <shearzone/continuum/process.h>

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
    /// Make a rename or a new file in @p dir durable.
    void sync_directory(const std::string &dir)
    {
      const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
      if (fd >= 0)
        {
          ::fsync(fd);
          ::close(fd);
        }
    }
  } // namespace

  StagedDirectory::StagedDirectory(const std::string &directory, MPI_Comm comm)
    : final_dir(output_directory_name(directory))
    , staging(final_dir + ".partial")
    , comm(comm)
  {
    std::string error;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        std::error_code ec;
        fs::remove_all(staging, ec);
        if (!ec)
          fs::create_directories(staging, ec);
        if (ec)
          error = "Cannot create the output directory '" + staging +
                  "': " + ec.message() + ". Fix: Output/Directory.";
      }
    error = Utilities::MPI::broadcast(comm, error, 0);
    if (!error.empty())
      throw OutputError(error);
  }

  void StagedDirectory::commit()
  {
    MPI_Barrier(comm);
    std::string error;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        std::error_code ec;
        const std::string previous = final_dir + ".previous";
        if (fs::exists(final_dir))
          {
            fs::remove_all(previous, ec);
            if (!ec)
              fs::rename(final_dir, previous, ec);
            if (ec)
              error = "Cannot keep the earlier '" + final_dir + "' as '" +
                      previous + "': " + ec.message();
          }
        if (error.empty())
          {
            fs::rename(staging, final_dir, ec);
            if (ec)
              error = "Cannot rename '" + staging + "' to '" + final_dir +
                      "': " + ec.message();
            else
              sync_directory(fs::path(final_dir).parent_path().empty() ?
                               "." :
                               fs::path(final_dir).parent_path().string());
          }
      }
    error = Utilities::MPI::broadcast(comm, error, 0);
    if (!error.empty())
      throw OutputError(error);
  }

  std::string output_directory_name(const std::string &directory)
  {
    std::string d = fs::path(directory).lexically_normal().string();
    while (d.size() > 1 && d.back() == '/')
      d.pop_back();
    const std::string last = fs::path(d).filename().string();
    if (d.empty() || d == "/" || last == "." || last == "..")
      throw InputError(
        "Parameter 'Directory' in subsection 'Output' must name a directory "
        "of its own, not '" +
        directory +
        "' (which is the current, a parent or the root directory). Fix: "
        "set Directory = output/my-run.");
    return d;
  }

  void write_file_atomically(const std::string &file, const std::string &text)
  {
    const std::string tmp = file + ".tmp";
    FILE *out = std::fopen(tmp.c_str(), "wb");
    bool ok = out != nullptr;
    if (ok)
      {
        ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
        ok = (std::fflush(out) == 0) && ok;
        ok = (::fsync(::fileno(out)) == 0) && ok;
        ok = (std::fclose(out) == 0) && ok;
      }
    std::error_code ec;
    if (ok)
      fs::rename(tmp, file, ec);
    if (!ok || ec)
      {
        fs::remove(tmp, ec);
        throw OutputError("Cannot write '" + file + "'");
      }
  }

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
                          .mu_s;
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
    std::ostringstream out;
    out << "x0,y0,x1,y1,x2,y2,x3,y3,shear_rate,material\n"
        << std::setprecision(9);
    for (const auto &part : parts)
      for (std::size_t i = 0; i + 9 < part.size(); i += 10)
        {
          for (unsigned int k = 0; k < 9; ++k)
            out << part[i + k] << ',';
          out << int(part[i + 9]) << '\n';
        }
    write_file_atomically(dir + "/cells.csv", out.str());
  }

  bool draw_with_script(const std::string &script, const std::string &dir)
  {
    const char *env = std::getenv("SHEARZONE_PYTHON");
    const std::string python = env ? env : SHEARZONE_PYTHON;
    const std::string log = dir + "/plot.log";
    if (!run_process({python, script, dir}, log).ok())
      {
        std::cerr << "warning: " << python << " " << script << " " << dir
                  << " failed (see " << log
                  << "); the picture is missing, the data are complete."
                  << std::endl;
        return false;
      }
    std::error_code ec;
    fs::remove(log, ec);
    return true;
  }

  bool draw_shear_rate_image(const std::string &dir)
  {
    return draw_with_script(SHEARZONE_SCRIPT_DIR "/plot_shear_rate.py", dir);
  }
} // namespace shearzone::continuum
