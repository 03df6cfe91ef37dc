#include <deal.II/base/mpi.h>

#include <deal.II/distributed/tria_base.h>

#include <deal.II/grid/grid_reordering.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <gmsh.h>
#include <shearzone/continuum/mesh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace shearzone::continuum
{
  using namespace dealii;

  namespace
  {
    /**
     * Vertex coordinates (x0, y0, x1, ...) and quad connectivity (four
     * vertex indices per cell, counter-clockwise) of the coarse mesh.
     */
    struct RawMesh
    {
      std::vector<double> xy;
      std::vector<unsigned int> quads;
    };

    RawMesh generate_with_gmsh(const geometry::SplitCylinder &g,
                               const double cell_size,
                               const bool subdivide)
    {
      const double R = g.radius();
      // A triangle of side a splits into three cells of about 0.4 a.
      const double lc = (subdivide ? 2.5 : 1.) * cell_size * R;
      const double a = g.chord_half_length();
      const auto e1 = g.interface_point(-a), e2 = g.interface_point(a);

      // Polar angles of the points the boundary must pass through: the cut
      // points and the chord ends (merged where they coincide).
      std::vector<double> angles = {M_PI, 0.,
                                    std::atan2(e1[1], e1[0]),
                                    std::atan2(e2[1], e2[0])};
      for (double &t : angles)
        if (t < 0.)
          t += 2 * M_PI;
      std::sort(angles.begin(), angles.end());
      std::vector<double> marks;
      for (const double t : angles)
        if (marks.empty() || t - marks.back() > 1e-10)
          marks.push_back(t);
      if (2 * M_PI - marks.back() + marks.front() < 1e-10)
        marks.pop_back();
      // Arcs of at most a quarter turn (gmsh needs arcs below pi).
      std::vector<double> nodes;
      for (std::size_t i = 0; i < marks.size(); ++i)
        {
          const double t0 = marks[i];
          const double t1 =
            (i + 1 < marks.size()) ? marks[i + 1] : marks[0] + 2 * M_PI;
          const int pieces = std::max(1, int(std::ceil((t1 - t0) / (M_PI / 2))));
          for (int k = 0; k < pieces; ++k)
            nodes.push_back(t0 + (t1 - t0) * k / pieces);
        }

      gmsh::initialize(0, nullptr, false);
      gmsh::option::setNumber("General.Terminal", 0);
      gmsh::option::setNumber("General.Verbosity", 0);
      gmsh::model::add("split_cylinder");
      namespace geo = gmsh::model::geo;
      const int centre = geo::addPoint(0, 0, 0, lc);
      std::vector<int> pts;
      for (const double t : nodes)
        pts.push_back(geo::addPoint(R * std::cos(t), R * std::sin(t), 0, lc));
      const auto node_of = [&](const geometry::Point2 &p) {
        double t = std::atan2(p[1], p[0]);
        if (t < 0.)
          t += 2 * M_PI;
        std::size_t best = 0;
        for (std::size_t i = 1; i < nodes.size(); ++i)
          if (std::abs(std::remainder(nodes[i] - t, 2 * M_PI)) <
              std::abs(std::remainder(nodes[best] - t, 2 * M_PI)))
            best = i;
        return best;
      };
      const std::size_t i1 = node_of(e1), i2 = node_of(e2);
      std::vector<int> arcs;
      for (std::size_t i = 0; i < pts.size(); ++i)
        arcs.push_back(
          geo::addCircleArc(pts[i], centre, pts[(i + 1) % pts.size()]));
      const int chord = geo::addLine(pts[i1], pts[i2]);
      // Loop 1: chord e1 -> e2, then the arcs counter-clockwise from e2 to
      // e1; loop 2: the arcs from e1 to e2, then the chord backwards.
      std::vector<int> loop1 = {chord}, loop2;
      for (std::size_t i = i2; i != i1; i = (i + 1) % pts.size())
        loop1.push_back(arcs[i]);
      for (std::size_t i = i1; i != i2; i = (i + 1) % pts.size())
        loop2.push_back(arcs[i]);
      loop2.push_back(-chord);
      const int s1 = geo::addPlaneSurface({geo::addCurveLoop(loop1)});
      const int s2 = geo::addPlaneSurface({geo::addCurveLoop(loop2)});
      geo::synchronize();
      gmsh::option::setNumber("General.NumThreads", 1);
      gmsh::option::setNumber("Mesh.Algorithm", 6); // frontal
      gmsh::option::setNumber("Mesh.Smoothing", 10);
      if (subdivide)
        gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 1); // all quads
      else
        {
          for (const int s : {s1, s2})
            gmsh::model::mesh::setRecombine(2, s);
          gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 3); // full quad
          gmsh::option::setNumber("Mesh.RecombineAll", 1);
        }
      gmsh::model::mesh::generate(2);

      std::vector<std::size_t> tags;
      std::vector<double> coord, param;
      gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, true, false);
      RawMesh raw;
      std::map<std::size_t, unsigned int> index;
      for (std::size_t i = 0; i < tags.size(); ++i)
        if (index.emplace(tags[i], index.size()).second)
          {
            raw.xy.push_back(coord[3 * i]);
            raw.xy.push_back(coord[3 * i + 1]);
          }
      std::vector<std::size_t> etags, enodes;
      gmsh::model::mesh::getElementsByType(2, etags, enodes); // triangles
      const bool has_triangles = !etags.empty();
      gmsh::model::mesh::getElementsByType(3, etags, enodes); // quads
      gmsh::finalize();
      if (has_triangles || etags.empty())
        throw std::runtime_error(
          "The coarse mesh generator did not produce an all-quadrilateral "
          "mesh; try another Mesh refinement/Coarse cell size.");
      for (const std::size_t t : enodes)
        raw.quads.push_back(index.at(t));
      return raw;
    }
  } // namespace

  void make_split_cylinder_mesh(Triangulation<2> &tria,
                                const geometry::SplitCylinder &g,
                                const double cell_size,
                                const bool subdivided_triangles)
  {
    MPI_Comm comm = MPI_COMM_SELF;
    if (const auto *ptria =
          dynamic_cast<const parallel::TriangulationBase<2> *>(&tria))
      comm = ptria->get_communicator();

    RawMesh raw;
    std::string error;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        try
          {
            raw = generate_with_gmsh(g, cell_size, subdivided_triangles);
          }
        catch (const std::exception &e)
          {
            error = e.what();
          }
      }
    error = Utilities::MPI::broadcast(comm, error, 0);
    if (!error.empty())
      throw std::runtime_error(error);
    raw.xy = Utilities::MPI::broadcast(comm, raw.xy, 0);
    raw.quads = Utilities::MPI::broadcast(comm, raw.quads, 0);

    std::vector<Point<2>> vertices(raw.xy.size() / 2);
    for (std::size_t i = 0; i < vertices.size(); ++i)
      vertices[i] = Point<2>(raw.xy[2 * i], raw.xy[2 * i + 1]);
    std::vector<CellData<2>> cells(raw.quads.size() / 4);
    for (std::size_t c = 0; c < cells.size(); ++c)
      {
        // gmsh orders quad vertices counter-clockwise, deal.II
        // lexicographically.
        const unsigned int *q = &raw.quads[4 * c];
        cells[c].vertices = {q[0], q[1], q[3], q[2]};
        cells[c].material_id = 0;
      }
    GridTools::invert_all_negative_measure_cells(vertices, cells);
    GridTools::consistently_order_cells(cells);
    tria.create_triangulation(vertices, cells, SubCellData());

    for (const auto &cell : tria.active_cell_iterators())
      {
        cell->set_material_id(g.material(to_point2(cell->center())));
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              cell->face(f)->set_boundary_id(
                cell->face(f)->center()[1] > 0. ? upper_wall_id :
                                                  lower_wall_id);
              cell->face(f)->set_manifold_id(circle_manifold_id);
            }
      }
    tria.set_manifold(circle_manifold_id, PolarManifold<2>(Point<2>()));
  }

  double min_cell_size(const Triangulation<2> &tria)
  {
    double h = std::numeric_limits<double>::max();
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        h = std::min(h, cell->diameter() / std::sqrt(2.));
    return Utilities::MPI::min(h, tria.get_communicator());
  }
} // namespace shearzone::continuum
