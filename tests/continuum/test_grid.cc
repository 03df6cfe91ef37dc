// The solution sampled on a regular grid (grid.csv, Output/Sample grid
// points): the valid flag, the values against an independent evaluation
// and against the exact zero-width solution, the table written by a run,
// bad input, and the same table on one and on several processes.
#include <deal.II/base/mpi.h>

#include <deal.II/numerics/vector_tools_point_gradient.h>
#include <deal.II/numerics/vector_tools_point_value.h>

#include <gtest/gtest.h>
#include <shearzone/continuum/output.h>
#include <shearzone/continuum/run.h>
#include <shearzone/continuum/solver.h>
#include <shearzone/geometry/split_cylinder.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

using namespace shearzone;
using namespace shearzone::continuum;
namespace fs = std::filesystem;

namespace
{
  bool serial()
  {
    return dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1;
  }

  std::string read_file(const std::string &name)
  {
    std::ifstream in(name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// A fresh directory name under the system's temporary directory.
  std::string scratch(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("shearzone-test-" + name);
    fs::remove_all(p);
    fs::remove_all(p.string() + ".partial");
    fs::remove_all(p.string() + ".previous");
    return p.string();
  }

  /// The default scene (mu_s 0.1 / 0.37, alpha 30 deg through the axis)
  /// scaled to R = 2 m and V = 0.5 m/s, so that the table's scaling by R
  /// and V shows; exactly two refinement cycles, quiet.
  const std::string scaled_scene = R"(
subsection Geometry
  set Radius = 2
end
subsection Material 1
  set Static friction = 0.1
end
subsection Material 2
  set Static friction = 0.37
end
subsection Loading
  set Wall speed = 0.5
end
subsection Mesh refinement
  set Adaptive cycles = 2
  set Target angle accuracy = 0
end
subsection Output
  set Verbosity = 0
  set Write fields = false
  set Write image = false
end
)";

  /// grid.csv read back: the header and the rows as numbers.
  struct Table
  {
    std::string header;
    std::vector<std::array<double, 6>> rows;
  };

  Table read_table(const std::string &file)
  {
    std::istringstream in(read_file(file));
    Table t;
    std::getline(in, t.header);
    for (std::string line; std::getline(in, line);)
      {
        std::array<double, 6> row{};
        std::stringstream ls(line);
        std::string cell;
        for (double &x : row)
          {
            std::getline(ls, cell, ',');
            x = std::stod(cell);
          }
        t.rows.push_back(row);
      }
    return t;
  }

  /// The scaled scene solved once for the tests of this file that need
  /// the solver itself (one process).
  class Grid : public ::testing::Test
  {
  protected:
    static void SetUpTestSuite()
    {
      dealii::ParameterHandler prm;
      RunParameters p;
      read_parameters(scaled_scene, prm, p, true);
      solver = std::make_unique<AntiplaneSolver>(p, MPI_COMM_WORLD);
      solver->run();
    }
    static void TearDownTestSuite() { solver.reset(); }

    void SetUp() override
    {
      if (!serial())
        GTEST_SKIP() << "serial test";
    }

    static std::unique_ptr<AntiplaneSolver> solver;
    static constexpr double R = 2., V = 0.5;
  };
  std::unique_ptr<AntiplaneSolver> Grid::solver;

  /// The exact zero-width path of the scaled scene, computed here.
  geometry::ExactPath exact_path_of_scene()
  {
    return geometry::exact_path(
      geometry::SplitCylinder(2., 30. * M_PI / 180., 0.), 0.1, 0.37);
  }
} // namespace

TEST_F(Grid, PointsAreRowMajorWithXFastestOverTheSquare)
{
  const unsigned int n = 11;
  const auto s = sample_on_grid(solver->velocity_field(), n);
  ASSERT_EQ(s.size(), n * n);
  for (unsigned int j = 0; j < n; ++j)
    for (unsigned int i = 0; i < n; ++i)
      {
        EXPECT_NEAR(s[j * n + i].x, -R + 2. * R * i / (n - 1), 1e-14);
        EXPECT_NEAR(s[j * n + i].y, -R + 2. * R * j / (n - 1), 1e-14);
      }
  // the ends and the middle exactly
  EXPECT_EQ(s[0].x, -R);
  EXPECT_EQ(s[n - 1].x, R);
  EXPECT_EQ(s[n * n - 1].y, R);
  EXPECT_EQ(s[5 * n + 5].x, 0.);
  EXPECT_EQ(s[5 * n + 5].y, 0.);
}

TEST_F(Grid, InvalidOutsideTheDiskValidInside)
{
  const unsigned int n = 101;
  const auto s = sample_on_grid(solver->velocity_field(), n);
  const geometry::SplitCylinder g(R, 30. * M_PI / 180., 0.);
  // (rim: the invalid points in the disk)
  unsigned int outside = 0, inside = 0, rim = 0;
  for (const GridSample &p : s)
    {
      const double r = std::hypot(p.x, p.y);
      if (r > R * (1. + 1e-9))
        {
          ++outside;
          EXPECT_FALSE(p.valid) << p.x << ", " << p.y;
          EXPECT_EQ(p.u, 0.);
          EXPECT_EQ(p.shear_rate, 0.);
          EXPECT_EQ(p.material, 0u);
        }
      // the boundary faces of the coarse mesh (about R/8 long) cut at most
      // (R/8)^2 / (8 R) = 0.002 R off the disk
      else if (r < 0.99 * R)
        {
          ++inside;
          EXPECT_TRUE(p.valid) << p.x << ", " << p.y;
          // the material of the side of the interface, 1 on it
          EXPECT_EQ(p.material, g.material({{p.x, p.y}}))
            << p.x << ", " << p.y;
          EXPECT_TRUE(std::isfinite(p.u) && std::isfinite(p.shear_rate));
        }
      // near the circle: invalid only outside the mesh's polygonal
      // boundary, where deal.II's own search finds no cell either
      else if (!p.valid)
        {
          ++rim;
          EXPECT_EQ(p.material, 0u);
          EXPECT_EQ(p.u, 0.);
          EXPECT_ANY_THROW(dealii::VectorTools::point_value(
            solver->mapping(), solver->dof_handler(), solver->solution(),
            dealii::Point<2>(p.x, p.y)))
            << p.x << ", " << p.y;
        }
    }
  EXPECT_GT(outside, 2000u);
  EXPECT_GT(inside, 7000u);
  // (measured: 24 of the 101 x 101 points)
  EXPECT_GT(rim, 0u);
  // the cut points A = (-R, 0) and B = (R, 0) are mesh vertices on the
  // circle: valid, with the walls' value there (0, between +-V/2)
  for (const std::size_t k : {std::size_t(50) * n, std::size_t(50) * n + 100})
    {
      EXPECT_TRUE(s[k].valid) << s[k].x << ", " << s[k].y;
      EXPECT_NEAR(s[k].u, 0., 1e-9 * V);
    }
}

TEST_F(Grid, ValuesAreThoseOfDealIIsPointEvaluation)
{
  // VectorTools::point_value and point_gradient look each point up on
  // their own (in one cell); the grid's points lie on a face only on the
  // interface line through the axis, left out for the gradient
  const unsigned int n = 61;
  const auto s = sample_on_grid(solver->velocity_field(), n);
  const geometry::SplitCylinder g(R, 30. * M_PI / 180., 0.);
  unsigned int compared = 0;
  // The points on the circle are left out: A and B are the corners of
  // several cells; (0, +-R) lie 7e-11 R outside the polygon (a boundary
  // vertex on the circle to gmsh's accuracy), within the sampling's
  // tolerance, beyond point_value's (1e-10 of the cell).
  for (const GridSample &p : s)
    if (p.valid && std::hypot(p.x, p.y) < R * (1. - 1e-9))
      {
        const dealii::Point<2> x(p.x, p.y);
        const double u = dealii::VectorTools::point_value(
          solver->mapping(), solver->dof_handler(), solver->solution(), x);
        EXPECT_NEAR(p.u, u, 1e-12 * V) << p.x << ", " << p.y;
        if (std::abs(g.signed_distance({{p.x, p.y}})) > 1e-9 * R)
          {
            const double rate =
              dealii::VectorTools::point_gradient(solver->mapping(),
                                                  solver->dof_handler(),
                                                  solver->solution(),
                                                  x)
                .norm();
            EXPECT_NEAR(p.shear_rate, rate, 1e-9 * (1. + rate))
              << p.x << ", " << p.y;
          }
        ++compared;
      }
  EXPECT_GT(compared, 2500u);
}

TEST_F(Grid, RigidBlocksMoveWithTheWallsAndUFollowsTheExactPath)
{
  const unsigned int n = 101;
  const auto s = sample_on_grid(solver->velocity_field(), n);
  const geometry::ExactPath exact = exact_path_of_scene();
  ASSERT_EQ(exact.kind, geometry::ExactPath::Kind::crossing);
  double largest_block_error = 0., largest_block_rate = 0.;
  unsigned int far = 0, near = 0;
  for (const GridSample &p : s)
    if (p.valid)
      {
        const double above = p.y - exact.height(p.x);
        // beyond a few of the zone's cells (R/32 after two cycles from
        // R/8): u has the sign of the side of the exact path
        if (std::abs(above) > 0.1 * R)
          {
            ++near;
            EXPECT_EQ(p.u > 0., above > 0.) << p.x << ", " << p.y;
          }
        // in the rigid blocks: +-V/2 to the accuracy of the quasi-static
        // solve, and the shear rate small against the zone's (V / R over
        // a width of a cell, 32 V/R or more)
        if (std::abs(above) > 0.3 * R)
          {
            ++far;
            largest_block_error =
              std::max(largest_block_error,
                       std::abs(p.u - (above > 0. ? V / 2 : -V / 2)) / V);
            largest_block_rate =
              std::max(largest_block_rate, p.shear_rate * R / V);
          }
      }
  EXPECT_GT(near, 5000u);
  EXPECT_GT(far, 3000u);
  // measured: 8.9e-5 V and 2.5e-4 V/R
  EXPECT_LT(largest_block_error, 1e-3);
  EXPECT_LT(largest_block_rate, 1e-2);
}

TEST_F(Grid, TableHasTheColumnsAndTheScaledValues)
{
  const unsigned int n = 31;
  const std::string dir = scratch("grid-table");
  fs::create_directories(dir);
  const std::size_t valid = write_grid_table(solver->velocity_field(), solver->parameters().loading.wall_speed, n, dir);
  const auto s = sample_on_grid(solver->velocity_field(), n);
  const Table t = read_table(dir + "/grid.csv");
  EXPECT_EQ(t.header,
            "x_over_R,y_over_R,u_over_V,shear_rate_R_over_V,material,valid");
  ASSERT_EQ(t.rows.size(), s.size());
  std::size_t counted = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    {
      const auto &r = t.rows[k];
      // (10 significant digits)
      EXPECT_NEAR(r[0], s[k].x / R, 1e-9);
      EXPECT_NEAR(r[1], s[k].y / R, 1e-9);
      EXPECT_NEAR(r[2], s[k].u / V, 1e-9);
      EXPECT_NEAR(r[3], s[k].shear_rate * R / V,
                  1e-9 * (1. + s[k].shear_rate * R / V));
      EXPECT_EQ(r[4], s[k].material);
      EXPECT_EQ(r[5], s[k].valid ? 1. : 0.);
      counted += s[k].valid;
    }
  EXPECT_EQ(valid, counted);
  fs::remove_all(dir);
}

TEST(GridOutput, RunWritesGridCsvOnlyWhenAsked)
{
  if (!serial())
    GTEST_SKIP() << "serial test";
  const std::string dir = scratch("grid-run");
  const std::string text = scaled_scene +
                           "subsection Mesh refinement\n set Adaptive cycles "
                           "= 0\nend\nsubsection Output\n set Directory = " +
                           dir + "\nend\n";
  run_scene(text + "subsection Output\n set Sample grid points = 21\nend\n",
            MPI_COMM_WORLD, true);
  const Table t = read_table(dir + "/grid.csv");
  EXPECT_EQ(t.header,
            "x_over_R,y_over_R,u_over_V,shear_rate_R_over_V,material,valid");
  ASSERT_EQ(t.rows.size(), 21u * 21u);
  // row 10 * 21 + 20 is (R, 0), the cut point B, where the walls' value
  // is 0; row 0 the corner (-R, -R), outside the disk
  EXPECT_EQ(t.rows[10 * 21 + 20][0], 1.);
  EXPECT_EQ(t.rows[10 * 21 + 20][1], 0.);
  EXPECT_EQ(t.rows[10 * 21 + 20][5], 1.);
  EXPECT_NEAR(t.rows[10 * 21 + 20][2], 0., 1e-9);
  EXPECT_EQ(t.rows[0][0], -1.);
  EXPECT_EQ(t.rows[0][1], -1.);
  EXPECT_EQ(t.rows[0][5], 0.);
  // the middle column's top point inside the upper block: u = +V/2
  EXPECT_NEAR(t.rows[19 * 21 + 10][2], 0.5, 1e-3);
  // the parameter is recorded; without it no grid.csv
  // (the entries of a subsection are aligned: spaces before the "=")
  EXPECT_TRUE(std::regex_search(read_file(dir + "/parameters.prm"),
                                std::regex("Sample grid points +=  *21\\b")));
  run_scene(text, MPI_COMM_WORLD, true);
  EXPECT_TRUE(fs::exists(dir + "/summary.json"));
  EXPECT_FALSE(fs::exists(dir + "/grid.csv"));
  fs::remove_all(dir);
  fs::remove_all(dir + ".previous");
}

TEST(GridOutput, OnePointPerAxisIsAnInputErrorNamingTheParameter)
{
  for (const char *n : {"1", "10002"})
    {
      const std::string dir = scratch("grid-bad");
      try
        {
          run_scene(scaled_scene + "subsection Output\n set Directory = " +
                      dir + "\n set Sample grid points = " + n + "\nend\n",
                    MPI_COMM_WORLD, true);
          ADD_FAILURE() << "no error for " << n;
        }
      catch (const InputError &e)
        {
          EXPECT_NE(std::string(e.what()).find("Sample grid points"),
                    std::string::npos)
            << e.what();
        }
      EXPECT_FALSE(fs::exists(dir));
      EXPECT_FALSE(fs::exists(dir + ".partial"));
    }
}

TEST(Mpi, GridCsvOfSeveralProcessesIsThatOfOne)
{
  const MPI_Comm world = MPI_COMM_WORLD;
  const unsigned int rank = dealii::Utilities::MPI::this_mpi_process(world);
  if (serial())
    GTEST_SKIP() << "run with mpirun -np 2";
  const std::string parallel_dir = fs::temp_directory_path() /
                                   "shearzone-test-grid-mpi",
                    serial_dir = parallel_dir + "-serial-" +
                                 std::to_string(rank);
  if (rank == 0)
    scratch("grid-mpi");
  scratch("grid-mpi-serial-" + std::to_string(rank));
  MPI_Barrier(world);
  const std::string text =
    scaled_scene + "subsection Output\n set Sample grid points = 61\nend\n";
  run_scene(text + "subsection Output\n set Directory = " + parallel_dir +
              "\nend\n",
            world, true);
  // every process solves the same scene alone, too
  run_scene(text + "subsection Output\n set Directory = " + serial_dir +
              "\nend\n",
            MPI_COMM_SELF, true);
  if (rank == 0)
    {
      const Table p = read_table(parallel_dir + "/grid.csv"),
                  s = read_table(serial_dir + "/grid.csv");
      EXPECT_EQ(p.header, s.header);
      ASSERT_EQ(p.rows.size(), s.rows.size());
      unsigned int valid = 0;
      for (std::size_t k = 0; k < p.rows.size(); ++k)
        {
          // the same points, cells and materials; the values to the
          // round-off of the parallel linear algebra
          for (const unsigned int c : {0u, 1u, 4u, 5u})
            EXPECT_EQ(p.rows[k][c], s.rows[k][c]) << "row " << k;
          EXPECT_NEAR(p.rows[k][2], s.rows[k][2], 1e-7) << "row " << k;
          EXPECT_NEAR(p.rows[k][3], s.rows[k][3],
                      1e-6 * (1. + std::abs(s.rows[k][3])))
            << "row " << k;
          valid += s.rows[k][5] == 1.;
        }
      EXPECT_GT(valid, 2500u);
    }
  MPI_Barrier(world);
  if (rank == 0)
    fs::remove_all(parallel_dir);
  fs::remove_all(serial_dir);
}
