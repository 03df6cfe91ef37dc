// Unit tests of the generated split-cylinder mesh.
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>

#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>
#include <shearzone/continuum/mesh.h>

#include <cmath>

using namespace dealii;
using namespace shearzone;

namespace
{
  double area(const Triangulation<2> &tria)
  {
    return GridTools::volume(tria, MappingQ<2>(1));
  }

  /// Largest distance by which a vertex lies on the wrong side of the
  /// interface for its cell's material.
  double worst_straddle(const Triangulation<2> &tria,
                        const geometry::SplitCylinder &g)
  {
    double worst = 0.;
    for (const auto &cell : tria.active_cell_iterators())
      for (const auto v : cell->vertex_indices())
        {
          const double d = g.signed_distance(continuum::to_point2(cell->vertex(v))) *
                           g.material1_side();
          const double wrong = cell->material_id() == 1 ? -d : d;
          worst = std::max(worst, wrong);
        }
    return worst;
  }
} // namespace

class MeshForScene : public ::testing::TestWithParam<std::tuple<double, double>>
{};

TEST_P(MeshForScene, ConformsAreaConvergesIdsAreRight)
{
  const auto [alpha_deg, c] = GetParam();
  const geometry::SplitCylinder g(1.5, alpha_deg * M_PI / 180., c * 1.5);
  for (const bool subdivided : {false, true})
    {
      SCOPED_TRACE(subdivided ? "subdivided triangles" : "quadrilaterals");
      Triangulation<2> tria;
      continuum::make_split_cylinder_mesh(tria, g, 0.25, subdivided);

      // cut points are vertices, and A is in material 1
      for (const auto &X : {g.point_a(), g.point_b()})
        {
          bool found = false;
          for (const auto &cell : tria.active_cell_iterators())
            for (const auto v : cell->vertex_indices())
              if (cell->vertex(v).distance(Point<2>(X[0], X[1])) < 1e-12)
                {
                  found = true;
                  if (X == g.point_a() &&
                      std::abs(g.signed_distance(X)) > 1e-9)
                    {
                      EXPECT_EQ(cell->material_id(), 1u);
                    }
                }
          EXPECT_TRUE(found);
        }

      const double exact = M_PI * 1.5 * 1.5;
      double previous_error = 1e300;
      for (unsigned int level = 0; level < 4; ++level)
        {
          EXPECT_LT(worst_straddle(tria, g), 1e-12) << "level " << level;
          const double err = std::abs(area(tria) - exact);
          // the polygonal boundary converges at second order
          EXPECT_LT(err, 0.3 * previous_error + 1e-13) << "level " << level;
          previous_error = err;
          for (const auto &cell : tria.active_cell_iterators())
            {
              EXPECT_EQ(cell->material_id(),
                        g.material(continuum::to_point2(cell->center())));
              for (const auto f : cell->face_indices())
                if (cell->face(f)->at_boundary())
                  {
                    const auto face = cell->face(f);
                    EXPECT_NEAR(face->vertex(0).norm(), 1.5, 1e-12);
                    EXPECT_EQ(face->boundary_id(),
                              face->center()[1] > 0. ? continuum::upper_wall_id :
                                                       continuum::lower_wall_id);
                  }
            }
          tria.refine_global(1);
        }
      EXPECT_LT(previous_error / exact, 1e-3);
    }
}

INSTANTIATE_TEST_SUITE_P(
  Scenes,
  MeshForScene,
  ::testing::Values(std::make_tuple(0., 0.),
                    std::make_tuple(30., 0.),
                    std::make_tuple(60., 0.),
                    std::make_tuple(85., 0.),
                    std::make_tuple(45., 0.5),
                    std::make_tuple(30., -0.9),
                    std::make_tuple(70., 0.9),
                    std::make_tuple(60., std::cos(60 * M_PI / 180.))));
