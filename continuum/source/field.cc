// The measurements of a velocity field shared by both continuum models
// (field.h).
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi_remote_point_evaluation.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/matrix_free/fe_point_evaluation.h>

#include <shearzone/common/errors.h>
#include <shearzone/continuum/field.h>
#include <shearzone/continuum/mesh.h>
#include <shearzone/geometry/zone_profile.h>
#include <shearzone/geometry/zone_width.h>

#include <algorithm>
#include <cmath>

namespace shearzone::continuum
{
  using namespace dealii;

  ZoneMeasurement measure_zone(const ScalarField &u, const double wall_speed)
  {
    const auto &fe = u.dofs.get_fe();
    const geometry::SplitCylinder &geom = u.geometry;
    MPI_Comm comm = u.dofs.get_communicator();
    // Samples on the interface faces, taken from the finer side (or from
    // material 1 where both sides are equally fine): at the Gauss points
    // (p + 1 per face for Q_p), the arc parameter s, the shear rate
    // averaged over the two sides, and u.
    const QGauss<1> face_quad(fe.degree + 1);
    FEFaceValues<2> fv(u.mapping, fe, face_quad,
                       update_values | update_gradients |
                         update_quadrature_points);
    std::vector<Tensor<1, 2>> grads(face_quad.size());
    std::vector<double> face_u(face_quad.size());
    // (s, value) pairs; the cell size of each sample's cell
    std::vector<double> rate_samples, u_samples, h_samples;

    // the gradient in the neighbour at a point of the shared face
    const auto gradient_at = [&](const auto &cell, const Point<2> &x) {
      const Quadrature<2> at(u.mapping.transform_real_to_unit_cell(cell, x));
      FEValues<2> nv(u.mapping, fe, at, update_gradients);
      nv.reinit(cell);
      std::vector<Tensor<1, 2>> g(1);
      nv.get_function_gradients(u.values, g);
      return g[0];
    };

    for (const auto &cell : u.dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto f : cell->face_indices())
          {
            if (cell->at_boundary(f) || cell->neighbor(f)->has_children())
              continue;
            const auto nb = cell->neighbor(f);
            if (nb->material_id() == cell->material_id())
              continue;
            if (!cell->neighbor_is_coarser(f) && cell->material_id() != 1)
              continue;
            fv.reinit(cell, f);
            const double h = cell->diameter() / std::sqrt(2.);
            fv.get_function_gradients(u.values, grads);
            fv.get_function_values(u.values, face_u);
            for (unsigned int q = 0; q < face_quad.size(); ++q)
              {
                const Point<2> &x = fv.quadrature_point(q);
                const Tensor<1, 2> g_nb = gradient_at(nb, x);
                const double s = geom.interface_coordinate(to_point2(x));
                rate_samples.push_back(s);
                rate_samples.push_back(0.5 * (grads[q].norm() + g_nb.norm()));
                u_samples.push_back(s);
                u_samples.push_back(face_u[q]);
                h_samples.push_back(s);
                h_samples.push_back(h);
              }
          }

    const auto gather_sorted = [&](const std::vector<double> &local) {
      std::vector<std::pair<double, double>> all;
      for (const auto &part : Utilities::MPI::all_gather(comm, local))
        for (std::size_t i = 0; i + 1 < part.size(); i += 2)
          all.emplace_back(part[i], part[i + 1]);
      std::sort(all.begin(), all.end());
      return all;
    };
    const auto rates = gather_sorted(rate_samples);
    const auto values = gather_sorted(u_samples);

    if (rates.empty())
      throw NumericalFailure("measure_zone: no interface faces found");
    const geometry::ZoneOnInterface z =
      geometry::measure_zone_on_interface(geom, rates, values, wall_speed);
    ZoneMeasurement m;
    m.refraction_point = z.refraction_point;
    m.phi1 = z.phi1;
    m.phi2 = z.phi2;
    m.max_shear_rate = z.max_shear_rate;
    m.zero_crossing = z.zero_crossing;
    m.centre_phi1 = z.centre_phi1;
    m.centre_phi2 = z.centre_phi2;
    if (z.zero_crossing)
      {
        // the cell of the sample nearest to the crossing
        const auto sizes = gather_sorted(h_samples);
        const double s0 = geom.interface_coordinate(*z.zero_crossing);
        const auto nearest = std::min_element(
          sizes.begin(), sizes.end(), [s0](const auto &a, const auto &b) {
            return std::abs(a.first - s0) < std::abs(b.first - s0);
          });
        m.crossing_cell_size = nearest->second;
      }
    return m;
  }

  double l1_error(const ScalarField &u, const geometry::ExactPath &exact,
                  const double wall_speed)
  {
    // Gauss points of a high order: the integrand jumps across the exact
    // path inside the cells it crosses.
    const QGauss<2> quad(6);
    FEValues<2> fev(u.mapping, u.dofs.get_fe(), quad,
                    update_values | update_quadrature_points |
                      update_JxW_values);
    std::vector<double> vals(quad.size());
    const double V = wall_speed;
    // The exact path is a polyline over x: its least and largest height
    // over [x0, x1] are at the ends or at vertices inside.
    const auto height_range = [&](const double x0, const double x1) {
      const double h0 = exact.height(x0), h1 = exact.height(x1);
      double lo = std::min(h0, h1), hi = std::max(h0, h1);
      for (const auto &v : exact.vertices)
        if (v[0] > x0 && v[0] < x1)
          {
            lo = std::min(lo, v[1]);
            hi = std::max(hi, v[1]);
          }
      return std::make_pair(lo, hi);
    };
    double local = 0.;
    for (const auto &cell : u.dofs.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fev.reinit(cell);
          fev.get_function_values(u.values, vals);
          // a cell wholly above or below the path (its box from the
          // vertices, widened by a tenth of its diameter for the curved
          // boundary cells) has one exact value at all its points
          Point<2> p0 = cell->vertex(0), p1 = p0;
          for (const auto v : cell->vertex_indices())
            for (unsigned int d = 0; d < 2; ++d)
              {
                p0[d] = std::min(p0[d], cell->vertex(v)[d]);
                p1[d] = std::max(p1[d], cell->vertex(v)[d]);
              }
          const double margin = 0.1 * cell->diameter();
          const auto [lo, hi] = height_range(p0[0] - margin, p1[0] + margin);
          const int side = p0[1] - margin > hi ? 1 :
                           p1[1] + margin < lo ? -1 :
                                                 0;
          for (unsigned int q = 0; q < quad.size(); ++q)
            {
              const Point<2> &x = fev.quadrature_point(q);
              const double u_exact =
                (side != 0 ? side > 0 : x[1] > exact.height(x[0])) ? V / 2 :
                                                                    -V / 2;
              local += std::abs(vals[q] - u_exact) * fev.JxW(q);
            }
        }
    return Utilities::MPI::sum(local, u.dofs.get_communicator()) /
           (V * u.geometry.radius());
  }

  std::vector<std::optional<PointSample>>
  sample_at_points(const ScalarField &u, const std::vector<Point<2>> &points)
  {
    const auto &tria = u.dofs.get_triangulation();
    // Each point in every owned cell that holds it, to 1e-6 in the cell's
    // reference coordinates, whichever process owns it; the values come
    // back to the process that asked.
    Utilities::MPI::RemotePointEvaluation<2> cache(1e-6);
    cache.reinit(points, tria, u.mapping);

    // per point and cell holding it: u, du/dx, du/dy, material id
    using Value = Tensor<1, 4>;
    const auto evaluate =
      [&](const ArrayView<Value> &values,
          const Utilities::MPI::RemotePointEvaluation<2>::CellData &data) {
        FEPointEvaluation<1, 2> point_evaluation(u.mapping, u.dofs.get_fe(),
                                                 update_values |
                                                   update_gradients);
        std::vector<double> local(u.dofs.get_fe().n_dofs_per_cell());
        for (unsigned int c = 0; c < data.cells.size(); ++c)
          {
            const DoFHandler<2>::active_cell_iterator cell(
              &tria, data.cells[c].first, data.cells[c].second, &u.dofs);
            const unsigned int first = data.reference_point_ptrs[c],
                               end = data.reference_point_ptrs[c + 1];
            const ArrayView<const Point<2>> unit_points(
              data.reference_point_values.data() + first, end - first);
            cell->get_dof_values(u.values, local.begin(), local.end());
            point_evaluation.reinit(cell, unit_points);
            point_evaluation.evaluate(local,
                                      dealii::EvaluationFlags::values |
                                        dealii::EvaluationFlags::gradients);
            for (unsigned int q = 0; q < unit_points.size(); ++q)
              {
                const Tensor<1, 2> g = point_evaluation.get_gradient(q);
                Value &v = values[first + q];
                v[0] = point_evaluation.get_value(q);
                v[1] = g[0];
                v[2] = g[1];
                v[3] = cell->material_id();
              }
          }
      };
    std::vector<Value> results, buffer;
    cache.evaluate_and_process<Value>(results, buffer, evaluate);

    // the results of point k are results[ptr[k]] to results[ptr[k + 1]]:
    // none outside the mesh, several on a face or a vertex
    const std::vector<unsigned int> &ptr = cache.get_point_ptrs();
    std::vector<std::optional<PointSample>> out(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      {
        const unsigned int m = ptr[k + 1] - ptr[k];
        if (m == 0)
          continue;
        Value sum;
        unsigned int material = numbers::invalid_unsigned_int;
        for (unsigned int r = ptr[k]; r < ptr[k + 1]; ++r)
          {
            sum += results[r];
            material =
              std::min(material, static_cast<unsigned int>(results[r][3]));
          }
        PointSample s;
        s.value = sum[0] / m;
        s.gradient = {{sum[1] / m, sum[2] / m}};
        s.material = material;
        out[k] = s;
      }
    return out;
  }

  nlohmann::json zone_widths_over_d(const ScalarField &u,
                                    const geometry::Point2 &crossing,
                                    const std::vector<double> &fractions,
                                    const std::array<double, 2> &d,
                                    const double wall_speed)
  {
    using nlohmann::json;
    const double R = u.geometry.radius(), half = 0.7 * R;
    const auto stations = geometry::zone_stations(
      geometry::SplitCylinder(1., u.geometry.alpha(),
                              u.geometry.offset() / R),
      {{crossing[0] / R, crossing[1] / R}}, fractions);
    // every station's points in one collective evaluation
    std::vector<Point<2>> points;
    std::vector<std::vector<double>> offsets(stations.size());
    for (std::size_t k = 0; k < stations.size(); ++k)
      {
        const auto &st = stations[k];
        // a quarter diameter, at most 401 samples on each side
        const double step = std::max(0.25 * d[st.material - 1], half / 400.);
        const long n = static_cast<long>(std::floor(half / step + 1e-9));
        for (long i = -n; i <= n; ++i)
          {
            const double t = i * step;
            offsets[k].push_back(t / R);
            points.emplace_back(R * st.point[0] + t * st.normal[0],
                                R * st.point[1] + t * st.normal[1]);
          }
      }
    const auto values = sample_at_points(u, points);
    json out = {{"material1", json::array()}, {"material2", json::array()}};
    std::size_t next = 0;
    for (std::size_t k = 0; k < stations.size(); ++k)
      {
        geometry::Profile p;
        for (const double t : offsets[k])
          {
            p.n.push_back(t);
            const auto &v = values[next++];
            p.u.push_back(v ? std::optional<double>(v->value / wall_speed) :
                              std::nullopt);
          }
        const auto width = geometry::zone_width(p);
        const unsigned int m = stations[k].material;
        const double d_over_R = d[m - 1] / R;
        out[m == 1 ? "material1" : "material2"].push_back(
          {{"s_over_R", stations[k].s},
           {"width", width ? json(*width / d_over_R) : json(nullptr)},
           {"err", nullptr}});
      }
    return out;
  }
} // namespace shearzone::continuum
