#include <deal.II/base/mpi.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>

#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <shearzone/common/csv.h>
#include <shearzone/continuum/output.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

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

  void write_cell_table(const ScalarField &u, const std::string &dir,
                        const double length_scale, const double rate_scale)
  {
    const auto &dofs = u.dofs;
    const QMidpoint<2> centre;
    FEValues<2> fev(u.mapping, dofs.get_fe(), centre, update_gradients);
    std::vector<Tensor<1, 2>> g(1);
    std::vector<double> local;
    for (const auto &cell : dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fev.reinit(cell);
          fev.get_function_gradients(u.values, g);
          // vertices in counter-clockwise order for a polygon
          for (const unsigned int v : {0u, 1u, 3u, 2u})
            {
              local.push_back(length_scale * cell->vertex(v)[0]);
              local.push_back(length_scale * cell->vertex(v)[1]);
            }
          local.push_back(rate_scale * g[0].norm());
          local.push_back(cell->material_id());
        }
    MPI_Comm comm = dofs.get_communicator();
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

  std::vector<GridSample> sample_on_grid(const ScalarField &u,
                                         const unsigned int n)
  {
    if (n < 2)
      throw std::invalid_argument("sample_on_grid: fewer than 2 points per "
                                  "axis");
    const auto &tria = u.dofs.get_triangulation();
    MPI_Comm comm = u.dofs.get_communicator();
    const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
    const double R = u.geometry.radius();

    // Under a mapping of degree 1 (the local solver's) the discrete domain is
    // the polygon of the boundary faces inscribed in the circle, so
    // convex: a point is in it if it lies on the inner side of every
    // boundary face. Process 0 gathers the faces (each owned by one
    // process) and asks only for the grid's points in it: a point outside
    // every cell makes the cell search try the whole mesh (about 30 ms
    // each on the default scene's final mesh), and the points of the disk
    // between the circle and the faces would not be found anyway. Under a
    // curved mapping every point of the disk is searched for.
    const auto *mapping_q =
      dynamic_cast<const MappingQ<2> *>(&u.mapping);
    const bool straight_faces = mapping_q && mapping_q->get_degree() == 1;
    std::vector<double> faces;
    for (const auto &cell : tria.active_cell_iterators())
      if (straight_faces && cell->is_locally_owned() && cell->at_boundary())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary())
            for (const unsigned int v : {0u, 1u})
              {
                faces.push_back(face->vertex(v)[0]);
                faces.push_back(face->vertex(v)[1]);
              }
    const std::vector<std::vector<double>> all_faces =
      Utilities::MPI::gather(comm, faces, 0);

    std::vector<GridSample> samples;
    std::vector<Point<2>> points;
    std::vector<std::size_t> sample_of_point;
    if (root)
      {
        // each face as its line's inward unit normal, its distance from
        // the origin and a margin: inside where normal . p <= distance +
        // margin. The margin, 1e-6 of the face's length, is about the cell
        // search's tolerance in the boundary cell, so that the points on a
        // face or at a boundary vertex (A, B, others to gmsh's accuracy,
        // some 1e-10 R) are searched for.
        struct Line
        {
          Tensor<1, 2> normal;
          double distance, margin;
        };
        std::vector<Line> lines;
        double inscribed = R;
        for (const auto &part : all_faces)
          for (std::size_t f = 0; f + 3 < part.size(); f += 4)
            {
              const Point<2> a(part[f], part[f + 1]),
                b(part[f + 2], part[f + 3]);
              Tensor<1, 2> normal({b[1] - a[1], a[0] - b[0]});
              const double length = normal.norm();
              normal /= length;
              if (normal * a < 0.)
                normal = -normal;
              lines.push_back({normal, normal * a, 1e-6 * length});
              inscribed = std::min(inscribed, normal * a);
            }
        const auto in_domain = [&](const Point<2> &p) {
          if (p.norm_square() > R * R * (1. + 1e-12))
            return false;
          if (!straight_faces || p.norm() <= inscribed)
            return true;
          for (const Line &line : lines)
            if (line.normal * p > line.distance + line.margin)
              return false;
          return true;
        };

        samples.resize(std::size_t(n) * n);
        // R (2 i - (n - 1)) / (n - 1): the grid symmetric about 0 in
        // floating point, its ends at -R and R exactly
        std::vector<double> coordinate(n);
        for (unsigned int i = 0; i < n; ++i)
          coordinate[i] = R * ((2. * i - (n - 1.)) / (n - 1.));
        for (unsigned int j = 0; j < n; ++j)
          for (unsigned int i = 0; i < n; ++i)
            {
              GridSample &s = samples[std::size_t(j) * n + i];
              s.x = coordinate[i];
              s.y = coordinate[j];
              const Point<2> p(s.x, s.y);
              if (in_domain(p))
                {
                  points.push_back(p);
                  sample_of_point.push_back(std::size_t(j) * n + i);
                }
            }
      }

    const std::vector<std::optional<PointSample>> values =
      sample_at_points(u, points);
    if (!root)
      return {};
    for (std::size_t k = 0; k < points.size(); ++k)
      if (values[k])
        {
          GridSample &s = samples[sample_of_point[k]];
          s.valid = true;
          s.u = values[k]->value;
          s.shear_rate = std::hypot(values[k]->gradient[0], values[k]->gradient[1]);
          s.material = values[k]->material;
        }
    return samples;
  }

  std::size_t write_grid_table(const ScalarField &u,
                               const double wall_speed,
                               const unsigned int n,
                               const std::string &dir)
  {
    const std::vector<GridSample> samples = sample_on_grid(u, n);
    if (samples.empty())
      return 0;
    const double R = u.geometry.radius(), V = wall_speed;
    CsvWriter csv({"x_over_R", "y_over_R", "u_over_V", "shear_rate_R_over_V",
                   "material", "valid"});
    std::size_t valid = 0;
    for (const GridSample &s : samples)
      {
        csv.add_row({s.x / R, s.y / R, s.u / V, s.shear_rate * R / V,
                     static_cast<long long>(s.material),
                     static_cast<long long>(s.valid)});
        valid += s.valid;
      }
    csv.write(dir + "/grid.csv");
    return valid;
  }

  bool draw_shear_rate_image(const std::string &dir)
  {
    return draw_with_script("plot_shear_rate.py", dir);
  }
} // namespace shearzone::continuum
