#include <shearzone/common/csv.h>
#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/common/revision.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/geometry/zone_profile.h>
#include <shearzone/rheology/calibration_table.h>
#include <shearzone/validation/report.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace shearzone::validation
{
  using nlohmann::json;
  namespace fs = std::filesystem;
  using geometry::Point2;

  namespace
  {
    constexpr double pi = M_PI;
    double deg(const double r) { return r * 180. / pi; }
    double rad(const double d) { return d * pi / 180.; }

    /// a number or null
    json num(const double x)
    {
      return std::isfinite(x) ? json(x) : json(nullptr);
    }
    double get(const json &j, const std::string &key)
    {
      const auto it = j.find(key);
      return it != j.end() && it->is_number() ? it->get<double>() :
                                                 std::nan("");
    }

    /// A CSV table of numbers by column (the project's own tables: a
    /// header line, then rows).
    struct Table
    {
      std::map<std::string, std::vector<double>> column;
      std::size_t rows = 0;
      const std::vector<double> &at(const std::string &name,
                                    const std::string &file) const
      {
        const auto it = column.find(name);
        if (it == column.end())
          throw InputError("The table '" + file + "' has no column '" + name +
                           "'. Fix: regenerate it with this revision.");
        return it->second;
      }
    };

    Table read_table(const std::string &file)
    {
      std::ifstream in(file);
      if (!in)
        throw InputError("Cannot read '" + file + "'.");
      std::string line;
      std::getline(in, line);
      std::vector<std::string> names;
      {
        std::stringstream h(line);
        std::string n;
        while (std::getline(h, n, ','))
          names.push_back(n);
      }
      Table t;
      std::vector<std::vector<double> *> cols;
      for (const auto &n : names)
        cols.push_back(&t.column[n]);
      std::size_t line_no = 1;
      while (std::getline(in, line))
        {
          ++line_no;
          if (line.empty())
            continue;
          std::stringstream r(line);
          std::string cell;
          std::size_t k = 0;
          while (std::getline(r, cell, ',') && k < cols.size())
            {
              char *end = nullptr;
              double x = std::strtod(cell.c_str(), &end);
              // text cells (a law's name, a window's) are not numbers
              if (end == cell.c_str())
                x = std::nan("");
              cols[k++]->push_back(x);
            }
          if (k != cols.size())
            throw InputError("'" + file + "', line " + std::to_string(line_no) +
                             ": " + std::to_string(k) + " cells, the header "
                             "has " + std::to_string(cols.size()) + ".");
          ++t.rows;
        }
      return t;
    }

    json read_json(const std::string &file)
    {
      std::ifstream in(file);
      if (!in)
        throw InputError("Cannot read '" + file + "'.");
      try
        {
          return json::parse(in);
        }
      catch (const std::exception &e)
        {
          throw InputError("'" + file + "' is not valid JSON (" + e.what() +
                           "). Fix: remove it; the run is then repeated.");
        }
    }

    /// The field @p value of a grid table (fields.csv, grid.csv).
    geometry::GridField grid_field(const Table &t, const std::string &file,
                                   const std::string &value)
    {
      const auto &v = t.at("valid", file);
      std::vector<unsigned char> valid(v.size());
      for (std::size_t i = 0; i < v.size(); ++i)
        valid[i] = v[i] == 1.;
      try
        {
          return geometry::GridField::from_nodes(t.at("x_over_R", file),
                                                 t.at("y_over_R", file),
                                                 t.at(value, file), valid);
        }
      catch (const std::invalid_argument &e)
        {
          throw InputError("'" + file + "': " + e.what() + ".");
        }
    }

    /// The block fields of fields.h5 (blocks/u_over_V, {blocks, ny, nx})
    /// on the mean field's grid; empty where the run did not store them.
    std::vector<geometry::GridField>
    block_fields(const std::string &file, const geometry::GridField &mean)
    {
      std::vector<geometry::GridField> out;
      if (!fs::is_regular_file(file))
        return out;
      H5E_auto2_t old_func;
      void *old_data;
      H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
      const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (f >= 0)
        {
          const char *name = "/blocks/u_over_V";
          int rank = 0;
          hsize_t dims[3] = {0, 0, 0};
          if (H5LTpath_valid(f, "/blocks", 1) > 0 &&
              H5LTpath_valid(f, name, 1) > 0 &&
              H5LTget_dataset_ndims(f, name, &rank) >= 0 && rank == 3 &&
              H5LTget_dataset_info(f, name, dims, nullptr, nullptr) >= 0 &&
              dims[1] == mean.ny && dims[2] == mean.nx)
            {
              std::vector<double> all(dims[0] * dims[1] * dims[2]);
              if (H5LTread_dataset_double(f, name, all.data()) >= 0)
                for (hsize_t b = 0; b < dims[0]; ++b)
                  {
                    geometry::GridField g = mean;
                    const std::size_t n = mean.nx * mean.ny;
                    std::copy(all.begin() + b * n, all.begin() + (b + 1) * n,
                              g.value.begin());
                    for (std::size_t k = 0; k < n; ++k)
                      g.valid[k] = g.valid[k] && std::isfinite(g.value[k]);
                    out.push_back(std::move(g));
                  }
            }
          H5Fclose(f);
        }
      H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
      return out;
    }

    double standard_error(const std::vector<double> &x)
    {
      const double n = x.size();
      if (n < 2)
        return std::nan("");
      double m = 0.;
      for (const double v : x)
        m += v / n;
      double s = 0.;
      for (const double v : x)
        s += (v - m) * (v - m);
      return std::sqrt(s / (n - 1.) / n);
    }

    /// The interface point whose angles to A and B best match (phi1,
    /// phi2): for the runs that stored the angles only.
    Point2 point_from_angles(const geometry::SplitCylinder &g, const double p1,
                             const double p2)
    {
      const double h = g.chord_half_length();
      double best_s = 0., best = 1e300;
      for (int k = -4000; k <= 4000; ++k)
        {
          const double s = 0.99 * h * k / 4000.;
          const auto a = g.angles_from_point(g.interface_point(s));
          const double e = std::abs(a[0] - p1) + std::abs(a[1] - p2);
          if (e < best)
            {
              best = e;
              best_s = s;
            }
        }
      return g.interface_point(best_s);
    }

    /// Standard error of a refraction point's position along the
    /// interface from its phi1's: sigma_s = sigma_phi1 / |d phi1 / ds|.
    double position_error(const geometry::SplitCylinder &g, const Point2 &p,
                          const double phi1_err_rad)
    {
      const double s = g.interface_coordinate(p), h = 1e-4;
      const double d = (g.angles_from_point(g.interface_point(s + h))[0] -
                        g.angles_from_point(g.interface_point(s - h))[0]) /
                       (2. * h);
      return std::abs(d) > 0. ? phi1_err_rad / std::abs(d) : std::nan("");
    }

    json point_json(const std::optional<Point2> &p)
    {
      return p ? json::array({(*p)[0], (*p)[1]}) : json(nullptr);
    }

    std::optional<Point2> point_of(const json &j, const std::string &key,
                                   const double scale = 1.)
    {
      const auto it = j.find(key);
      if (it == j.end() || !it->is_array() || it->size() != 2)
        return std::nullopt;
      return Point2{{(*it)[0].get<double>() / scale,
                     (*it)[1].get<double>() / scale}};
    }

    json exact_json(const geometry::ExactPath &p)
    {
      json v = json::array();
      for (const auto &x : p.vertices)
        v.push_back({x[0], x[1]});
      return {{"vertices_over_R", v},
              {"path", p.kind_name()},
              {"phi1_deg", p.phi1 ? json(deg(*p.phi1)) : json(nullptr)},
              {"phi2_deg", p.phi2 ? json(deg(*p.phi2)) : json(nullptr)}};
    }

    std::vector<SphereMaterial> read_spheres(const std::string &file)
    {
      const Table t = read_table(file);
      const auto &x = t.at("x_over_R", file), &y = t.at("y_over_R", file),
                 &m = t.at("material", file), &g = t.at("group", file);
      std::vector<SphereMaterial> out;
      for (std::size_t i = 0; i < t.rows; ++i)
        if (g[i] == 0.)
          out.push_back({x[i], y[i], m[i] == 0. ? 1u : 2u});
      return out;
    }

    /// sin phi1 / sin phi2 and its error from the angles' (degrees)
    std::pair<double, double> sin_ratio(const double p1, const double e1,
                                        const double p2, const double e2)
    {
      const double a = rad(p1), b = rad(p2);
      const double q = std::sin(a) / std::sin(b);
      return {q, std::abs(q) * std::hypot(rad(e1) / std::tan(a),
                                          std::isfinite(e2) ?
                                            rad(e2) / std::tan(b) :
                                            0.)};
    }

    /// One verdict: the model's value against the DEM's.
    json verdict(const Tolerances &tol, const std::string &quantity,
                 const double dem, const double dem_err,
                 const std::string &model, const double value,
                 const double value_err = 0.)
    {
      const double diff = value - dem;
      const double e = std::hypot(std::isfinite(dem_err) ? dem_err : 0.,
                                  std::isfinite(value_err) ? value_err : 0.);
      const bool has_error = std::isfinite(dem_err) && dem_err > 0.;
      const double sigmas = has_error ? diff / e : std::nan("");
      const double percent =
        std::abs(dem) > 0. ? 100. * diff / std::abs(dem) : std::nan("");
      // undecided (null) where either value is missing
      json pass = nullptr;
      if (std::isfinite(sigmas))
        pass = std::abs(sigmas) <= tol.sigmas;
      else if (std::isfinite(percent))
        pass = std::abs(percent) <= tol.percent;
      if (!std::isfinite(dem) || !std::isfinite(value))
        pass = nullptr;
      return {{"quantity", quantity}, {"dem", num(dem)},
              {"dem_err", num(has_error ? dem_err : std::nan(""))},
              {"model", model},       {"value", num(value)},
              {"value_err", num(value_err > 0. ? value_err : std::nan(""))},
              {"difference_sigmas", num(sigmas)},
              {"difference_percent", num(percent)},
              {"pass", pass}};
    }

    /**
     * Each run's centre-line ratio against the reference set-up's: the
     * run of the first group (`Runs 1`) with the same frictions, angle and
     * offset, with what differs between them. Runs without such a
     * reference, or without a ratio, are left out.
     */
    json comparisons(const Campaign &c, const json &runs)
    {
      const auto ratio_of = [&](const std::string &name) -> const json * {
        for (const auto &r : runs)
          if (r["name"] == name && r["centre_sin_ratio"].is_number() &&
              r["centre_sin_ratio_err"].is_number())
            return &r;
        return nullptr;
      };
      const auto text = [](const double x) {
        std::ostringstream o;
        o << x;
        return o.str();
      };
      json out = json::array();
      for (const RunSpec &x : c.runs)
        {
          if (x.group == 1)
            continue;
          const json *rx = ratio_of(x.name());
          if (!rx)
            continue;
          for (const RunSpec &y : c.runs)
            {
              if (y.group != 1 || y.system.mu1 != x.system.mu1 ||
                  y.system.mu2 != x.system.mu2 || y.alpha_deg != x.alpha_deg ||
                  y.offset_over_R != x.offset_over_R)
                continue;
              const json *ry = ratio_of(y.name());
              if (!ry)
                continue;
              json differs = json::array();
              const auto differ = [&](const bool d, const std::string &what,
                                      const std::string &a, const std::string &b) {
                if (d)
                  differs.push_back(what + " " + a + " against " + b);
              };
              differ(x.system.name != y.system.name, "system", x.system.name,
                     y.system.name);
              differ(x.inertial_number != y.inertial_number, "inertial number",
                     text(x.inertial_number), text(y.inertial_number));
              differ(x.radius != y.radius, "radius", text(x.radius),
                     text(y.radius) + " r_min");
              differ(x.length != y.length, "length", text(x.length),
                     text(y.length) + " r_min");
              differ(x.transient != y.transient, "transient", text(x.transient),
                     text(y.transient) + " d");
              differ(x.averaging != y.averaging, "averaging window",
                     text(x.averaging), text(y.averaging) + " d");
              differ(x.blocks != y.blocks, "blocks", std::to_string(x.blocks),
                     std::to_string(y.blocks));
              differ(x.mixing != y.mixing, "friction mixing", x.mixing, y.mixing);
              differ(x.wall_roughness != y.wall_roughness, "wall roughness",
                     x.wall_roughness, y.wall_roughness);
              differ(x.preparation != y.preparation, "preparation",
                     x.preparation, y.preparation);
              differ(x.engine != y.engine, "engine", x.engine, y.engine);
              const double a = (*rx)["centre_sin_ratio"], ea = (*rx)["centre_sin_ratio_err"],
                           b = (*ry)["centre_sin_ratio"], eb = (*ry)["centre_sin_ratio_err"];
              const double e = std::hypot(ea, eb);
              out.push_back({{"run", x.name()},
                             {"reference", y.name()},
                             {"differs_in", differs},
                             {"ratio", a},
                             {"ratio_err", ea},
                             {"reference_ratio", b},
                             {"reference_ratio_err", eb},
                             {"difference", a - b},
                             {"difference_err", e},
                             {"difference_sigmas", num(e > 0. ? (a - b) / e : std::nan(""))},
                             {"difference_percent", num(100. * (a - b) / b)}});
            }
        }
      return out;
    }

    std::string machine_name()
    {
      char host[256] = {0};
      gethostname(host, sizeof host - 1);
      return host;
    }

    std::string os_name()
    {
      std::ifstream in("/etc/os-release");
      std::string line;
      while (std::getline(in, line))
        if (line.rfind("PRETTY_NAME=", 0) == 0)
          {
            std::string v = line.substr(12);
            v.erase(std::remove(v.begin(), v.end(), '"'), v.end());
            return v;
          }
      return "unknown";
    }

    /// The widths of a station list in d, as report.json's
    /// zone_width_over_d.
    json widths_json(const std::vector<StationProfile> &p, const double d_over_R)
    {
      json out = {{"material1", json::array()}, {"material2", json::array()}};
      for (const auto &s : p)
        {
          out[s.station.material == 1 ? "material1" : "material2"].push_back(
            {{"s_over_R", s.station.s},
             {"width", s.width ? num(*s.width / d_over_R) : json(nullptr)},
             {"err", s.width_error ? num(*s.width_error / d_over_R) :
                                     json(nullptr)}});
        }
      return out;
    }

    /// RMS of the difference of two sets of profiles where both are defined.
    double rms_difference(const std::vector<StationProfile> &a,
                          const std::vector<StationProfile> &b)
    {
      double sum = 0.;
      std::size_t n = 0;
      for (std::size_t k = 0; k < a.size() && k < b.size(); ++k)
        for (std::size_t i = 0; i < a[k].mean.u.size() && i < b[k].mean.u.size();
             ++i)
          if (a[k].mean.u[i] && b[k].mean.u[i])
            {
              const double d = *a[k].mean.u[i] - *b[k].mean.u[i];
              sum += d * d;
              ++n;
            }
      return n ? std::sqrt(sum / n) : std::nan("");
    }
  } // namespace

  InterfaceFit fit_interface(const std::vector<SphereMaterial> &spheres,
                             const double alpha_deg, const double offset,
                             const double window_deg)
  {
    std::size_t n1 = 0;
    for (const auto &s : spheres)
      n1 += s.material == 1;
    if (n1 == 0 || n1 == spheres.size())
      throw std::invalid_argument("an interface fit needs spheres of both "
                                  "materials");
    // misclassified spheres of the line at angle a (radians) and offset c:
    // material 1 where x cos a - y sin a < c
    const auto count = [&](const double a, const double c) {
      std::size_t wrong = 0;
      for (const auto &s : spheres)
        {
          const double sd = s.x * std::cos(a) - s.y * std::sin(a) - c;
          wrong += (s.material == 1) != (sd < 0.);
        }
      return wrong;
    };
    InterfaceFit best;
    best.spheres = spheres.size();
    best.misclassified_nominal = count(rad(alpha_deg), offset);
    best.misclassified = spheres.size() + 1;
    const int steps = static_cast<int>(std::lround(window_deg / 0.02));
    std::vector<std::pair<double, int>> proj(spheres.size());
    for (int k = -steps; k <= steps; ++k)
      {
        const double a_deg = alpha_deg + 0.02 * k;
        const double a = rad(a_deg);
        for (std::size_t i = 0; i < spheres.size(); ++i)
          proj[i] = {spheres[i].x * std::cos(a) - spheres[i].y * std::sin(a),
                     spheres[i].material == 1 ? 1 : 2};
        std::sort(proj.begin(), proj.end());
        // c below every sphere: every material-1 sphere is wrong
        std::size_t wrong = n1, best_here = wrong;
        std::size_t first = 0, last = 0; // best c between proj[first-1] and proj[last]
        bool in_best = true;
        for (std::size_t i = 0; i < proj.size(); ++i)
          {
            // c moves past sphere i
            wrong += proj[i].second == 1 ? -1 : 1;
            if (wrong < best_here)
              {
                best_here = wrong;
                first = last = i + 1;
                in_best = true;
              }
            else if (wrong == best_here && in_best)
              last = i + 1;
            else
              in_best = in_best && wrong == best_here;
          }
        const auto c_at = [&](const std::size_t j) {
          // c just past j spheres: midway between sphere j-1 and sphere j
          if (j == 0)
            return proj.front().first - 1e-6;
          if (j >= proj.size())
            return proj.back().first + 1e-6;
          return 0.5 * (proj[j - 1].first + proj[j].first);
        };
        const double c = 0.5 * (c_at(first) + c_at(last));
        const bool better =
          best_here < best.misclassified ||
          (best_here == best.misclassified &&
           std::abs(a_deg - alpha_deg) < std::abs(best.alpha_deg - alpha_deg));
        if (better)
          {
            best.misclassified = best_here;
            best.alpha_deg = a_deg;
            best.offset_over_R = c;
          }
      }
    return best;
  }

  std::vector<StationProfile>
  station_profiles(const geometry::GridField &u,
                   const std::vector<geometry::GridField> &blocks,
                   const std::vector<geometry::Station> &stations,
                   const double half_length, const double step)
  {
    std::vector<StationProfile> out;
    for (const auto &st : stations)
      {
        StationProfile p;
        p.station = st;
        p.mean = geometry::sample_profile(u, st, half_length, step);
        p.width = geometry::zone_width(p.mean);
        if (blocks.size() >= 2)
          {
            std::vector<geometry::Profile> bp;
            std::vector<double> widths;
            for (const auto &b : blocks)
              {
                bp.push_back(geometry::sample_profile(b, st, half_length, step));
                if (const auto w = geometry::zone_width(bp.back()))
                  widths.push_back(*w);
              }
            if (widths.size() == blocks.size())
              p.width_error = standard_error(widths);
            for (std::size_t i = 0; i < p.mean.n.size(); ++i)
              {
                std::vector<double> v;
                for (const auto &b : bp)
                  if (b.u[i])
                    v.push_back(*b.u[i]);
                p.error.push_back(v.size() == blocks.size() ?
                                    std::optional<double>(standard_error(v)) :
                                    std::nullopt);
              }
          }
        out.push_back(std::move(p));
      }
    return out;
  }

  std::optional<CentreCrossing>
  centre_crossing(const geometry::GridField &u,
                  const geometry::SplitCylinder &geom, const double step)
  {
    // the samples along the chord where u is defined, and |du/ds| between
    // them: the DEM's measurement of its centre line on the interface
    std::vector<std::pair<double, double>> values, rates;
    const double h = geom.chord_half_length();
    for (double s = -h; s <= h; s += step)
      if (const auto v = u.at(geom.interface_point(s)))
        values.emplace_back(s, *v);
    if (values.size() < 2)
      return std::nullopt;
    for (std::size_t i = 0; i + 1 < values.size(); ++i)
      rates.emplace_back(0.5 * (values[i].first + values[i + 1].first),
                         std::abs(values[i + 1].second - values[i].second) /
                           (values[i + 1].first - values[i].first));
    rates.push_back(rates.back());
    const auto m = geometry::measure_zone_on_interface(geom, rates, values, 1.);
    if (!m.zero_crossing)
      return std::nullopt;
    return CentreCrossing{*m.zero_crossing, deg(m.centre_phi1), deg(m.centre_phi2)};
  }

  nlohmann::json write_report(const Campaign &c)
  {
    const std::string report_dir = c.directory + "/report";
    fs::create_directories(report_dir);
    const auto table = rheology::CalibrationTable::read(c.table);
    const auto law = [&](const double mu) -> const rheology::CalibratedMaterial & {
      return table.find(mu, "Parameter 'Systems' in subsection 'Campaign'");
    };
    const Tolerances &tol = c.tolerances;

    json report;
    report["revision"] = revision();
    report["campaign"] = {{"name", c.name},
                          {"file", c.file},
                          {"directory", c.directory},
                          {"parameters", c.complete}};
    report["machine"] = {{"hostname", machine_name()},
                         {"cpus", std::thread::hardware_concurrency()},
                         {"os", os_name()},
                         {"shearzone", revision()}};
    report["tolerances"] = {{"sigmas", tol.sigmas},
                            {"percent", tol.percent},
                            {"velocity_rms", tol.velocity_rms}};
    report["systems"] = json::array();
    for (const auto &s : c.systems)
      report["systems"].push_back(
        {{"name", s.name}, {"mu1", s.mu1}, {"mu2", s.mu2}});

    // Fig. 3: mu_eff against mu at I = 0 and at the campaign's targets
    {
      std::vector<double> levels{0.};
      std::vector<double> used;
      for (const auto &r : c.runs)
        {
          if (std::find(levels.begin(), levels.end(), r.inertial_number) ==
              levels.end())
            levels.push_back(r.inertial_number);
          for (const double mu : {r.system.mu1, r.system.mu2})
            if (std::find(used.begin(), used.end(), mu) == used.end())
              used.push_back(mu);
        }
      std::sort(levels.begin(), levels.end());
      std::sort(used.begin(), used.end());
      json curves = json::array();
      for (const double I : levels)
        {
          json points = json::array();
          for (const auto &m : table.materials)
            points.push_back({{"mu", m.mu},
                              {"mu_eff", num(m.evaluate(I))},
                              {"err", num(m.standard_error(I))}});
          std::ostringstream label;
          label << "I = " << I;
          curves.push_back({{"I", I},
                            {"label", I == 0. ? "quasi-static" : label.str()},
                            {"points", points}});
        }
      json measured = json::array();
      const std::string points_file =
        (fs::path(c.table).parent_path() / "points.csv").string();
      if (fs::is_regular_file(points_file))
        {
          const Table t = read_table(points_file);
          for (std::size_t i = 0; i < t.rows; ++i)
            measured.push_back({{"mu", t.at("mu", points_file)[i]},
                                {"I", t.at("I", points_file)[i]},
                                {"mu_eff", t.at("mu_eff", points_file)[i]},
                                {"err", t.at("mu_eff_err", points_file)[i]}});
        }
      // Snell's ratio mu_eff2 / mu_eff1 of each pair of frictions the runs
      // use, against I, with the range both laws' points cover
      json ratio_curves = json::array();
      std::vector<std::pair<double, double>> pairs;
      for (const auto &r : c.runs)
        {
          const std::pair<double, double> q{r.system.mu1, r.system.mu2};
          if (std::find(pairs.begin(), pairs.end(), q) == pairs.end())
            pairs.push_back(q);
        }
      for (const auto &[mu1, mu2] : pairs)
        {
          const auto &l1 = law(mu1), &l2 = law(mu2);
          const auto ratio = [&](const double I) {
            const double a = l1.evaluate(I), b = l2.evaluate(I);
            return std::pair<double, double>{
              b / a, b / a * std::hypot(l1.standard_error(I) / a,
                                        l2.standard_error(I) / b)};
          };
          json points = json::array();
          for (int k = 0; k <= 48; ++k)
            {
              const double I = std::pow(10., -4. + 3. * k / 48.);
              const auto [q, e] = ratio(I);
              points.push_back({{"I", I}, {"ratio", num(q)}, {"err", num(e)}});
            }
          json names = json::array();
          for (const auto &sys : c.systems)
            if (sys.mu1 == mu1 && sys.mu2 == mu2)
              names.push_back(sys.name);
          const auto [q0, e0] = ratio(0.);
          ratio_curves.push_back({{"systems", names},
                                  {"mu1", mu1},
                                  {"mu2", mu2},
                                  {"quasi_static", num(q0)},
                                  {"quasi_static_err", num(e0)},
                                  {"I_min", std::max(l1.I_min, l2.I_min)},
                                  {"I_max", std::min(l1.I_max, l2.I_max)},
                                  {"points", points}});
        }
      report["calibration"] = {{"table", c.table},
                               {"curves", curves},
                               {"measured", measured},
                               {"materials_used", used},
                               {"ratio_curves", ratio_curves}};
    }

    CsvWriter profiles({"run", "source", "material", "station", "s_over_R",
                        "n_over_d", "u_over_V", "u_err"});
    json runs = json::array(), all_verdicts = json::array();
    for (const RunSpec &spec : c.runs)
      {
        const std::string dir = c.run_directory(spec);
        if (!fs::is_regular_file(dir + "/summary.json"))
          continue;
        const json s = read_json(dir + "/summary.json");
        const std::string name = spec.name();
        const double alpha = spec.alpha_deg;
        const geometry::SplitCylinder geom(1., rad(alpha), spec.offset_over_R);
        const auto &law1 = law(spec.system.mu1), &law2 = law(spec.system.mu2);
        const double I_zone = get(s, "I_zone");
        const double r_m = get(s, "R_over_Rmin") * c.dem.min_radius;
        const double d = get(s, "mean_diameter"), d_over_R = d / r_m;
        const double V = get(s, "wall_speed");

        json r;
        r["name"] = name;
        r["system"] = spec.system.name;
        r["mu1"] = spec.system.mu1;
        r["mu2"] = spec.system.mu2;
        r["alpha_deg"] = alpha;
        r["offset_over_R"] = spec.offset_over_R;
        r["R_over_Rmin"] = num(get(s, "R_over_Rmin"));
        r["length_over_Rmin"] = num(get(s, "length_over_Rmin"));
        r["particles"] = s.value("spheres", 0);
        r["engine"] = spec.engine;
        r["friction_mixing"] = spec.mixing;
        r["wall_roughness"] = spec.wall_roughness;
        r["preparation"] = spec.preparation;
        r["group"] = spec.group;
        r["I_target"] = spec.inertial_number;
        r["I_zone"] = num(I_zone);
        for (const auto &[key, src] :
             std::vector<std::pair<std::string, std::string>>{
               {"phi1_deg", "phi1_deg"},
               {"phi1_err", "phi1_deg_err"},
               {"phi2_deg", "phi2_deg"},
               {"phi2_err", "phi2_deg_err"},
               {"centre_phi1_deg", "centre_line_phi1_deg"},
               {"centre_phi1_err", "centre_line_phi1_deg_err"},
               {"centre_phi2_deg", "centre_line_phi2_deg"},
               {"centre_phi2_err", "centre_line_phi2_deg_err"}})
          r[key] = num(get(s, src));
        const double l1 = law1.evaluate(I_zone), l2 = law2.evaluate(I_zone);
        const double e1 = law1.standard_error(I_zone),
                     e2 = law2.standard_error(I_zone);
        const double ratio_I = l2 / l1;
        const double ratio_I_err = ratio_I * std::hypot(e1 / l1, e2 / l2);
        r["ratio_expected_at_I"] = num(ratio_I);
        r["ratio_expected_at_I_err"] = num(ratio_I_err);
        r["ratio_expected_quasi_static"] =
          num(law2.evaluate(0.) / law1.evaluate(0.));
        r["calibration_extrapolated"] =
          I_zone < std::min(law1.I_min, law2.I_min) ||
          I_zone > std::max(law1.I_max, law2.I_max);
        r["directory"] = fs::relative(dir, report_dir).string();
        r["revision"] = s.value("revision", "");
        r["wall_seconds"] = num(get(s, "wall_seconds"));
        r["steps"] = s.value("steps", 0);
        r["particle_steps_per_second"] = num(get(s, "particle_steps_per_second"));
        r["steady"] = s.contains("halves") ? s["halves"].value("steady", false) :
                                             false;
        r["wall_speed"] = num(V);
        r["mean_diameter"] = num(d);
        r["pressure"] = c.dem.pressure;
        for (const unsigned int k : {1u, 2u})
          {
            const std::string m = std::to_string(k);
            const auto &lk = k == 1 ? law1 : law2;
            r["zone_friction" + m] = num(get(s, "zone_friction" + m));
            r["zone_friction" + m + "_err"] = num(get(s, "zone_friction" + m + "_err"));
            r["zone_inertial" + m] = num(get(s, "zone_inertial" + m));
            r["friction" + m + "_expected_at_zone_I"] =
              num(lk.evaluate(get(s, "zone_inertial" + m)));
          }

        // the zone's points on the interface: stored by the run, or
        // rebuilt from its angles
        const bool crosses = s.value("zone_crosses_interface", true);
        std::optional<Point2> p_max = point_of(s, "refraction_point_over_R"),
                              p_centre = point_of(s, "centre_line_point_over_R");
        if (!p_max && crosses && std::isfinite(get(s, "phi1_deg")))
          p_max = point_from_angles(geom, rad(get(s, "phi1_deg")),
                                    rad(get(s, "phi2_deg")));
        if (!s.contains("centre_line_point_over_R") && crosses &&
            std::isfinite(get(s, "centre_line_phi1_deg")))
          p_centre = point_from_angles(geom, rad(get(s, "centre_line_phi1_deg")),
                                       rad(get(s, "centre_line_phi2_deg")));
        r["refraction_point_over_R"] = point_json(p_max);
        r["centre_point_over_R"] = point_json(p_centre);
        r["exact_path"] = {
          {"quasi-static",
           exact_json(geometry::exact_path(geom, law1.evaluate(0.),
                                           law2.evaluate(0.)))},
          {"at_I_zone", exact_json(geometry::exact_path(geom, l1, l2))}};

        // the material boundary of the spheres when the shear started:
        // fitted where the run wrote them, else known by construction
        // (materials set by the side of the nominal interface then)
        if (fs::is_regular_file(dir + "/spheres_shear_start.csv"))
          {
            const auto fit0 =
              fit_interface(read_spheres(dir + "/spheres_shear_start.csv"),
                            alpha, spec.offset_over_R);
            r["interface_before_shear"] = {
              {"alpha_deg", fit0.alpha_deg},
              {"offset_over_R", fit0.offset_over_R},
              {"misclassified", fit0.misclassified},
              {"misclassified_nominal", fit0.misclassified_nominal},
              {"source", "fitted to spheres_shear_start.csv"}};
          }
        else if (s.value("preparation", std::string("first material")) ==
                 "first material")
          r["interface_before_shear"] = {
            {"alpha_deg", alpha},
            {"offset_over_R", spec.offset_over_R},
            {"misclassified", 0},
            {"misclassified_nominal", 0},
            {"source", "the nominal interface: the materials were set by its "
                       "side when the shear started"}};
        else
          r["interface_before_shear"] = nullptr;

        // the material boundary of the spheres at the end
        std::optional<geometry::SplitCylinder> measured_geom;
        std::optional<geometry::ExactPath> measured_exact;
        if (fs::is_regular_file(dir + "/spheres.csv"))
          {
            const auto fit = fit_interface(read_spheres(dir + "/spheres.csv"),
                                           alpha, spec.offset_over_R);
            r["interface_alpha_deg"] = fit.alpha_deg;
            r["interface_offset_over_R"] = fit.offset_over_R;
            r["interface_misclassified"] = fit.misclassified;
            r["interface_misclassified_nominal"] = fit.misclassified_nominal;
            // Snell's path for the measured interface (the geometry's
            // convention: 0 <= alpha < 90 degrees)
            if (fit.alpha_deg >= 0. && fit.alpha_deg < 90. &&
                std::abs(fit.offset_over_R) < 1.)
              {
                const geometry::SplitCylinder measured(1., rad(fit.alpha_deg),
                                                       fit.offset_over_R);
                if (!measured.cut_points_in_same_material())
                  {
                    measured_geom = measured;
                    measured_exact = geometry::exact_path(measured, l1, l2);
                    r["exact_path"]["at_I_zone_measured_interface"] =
                      exact_json(*measured_exact);
                  }
              }
          }

        // profiles across the zone at the stations of the DEM's centre line
        const Table fields = read_table(dir + "/fields.csv");
        const auto u_dem = grid_field(fields, dir + "/fields.csv", "u_over_V");
        const auto blocks = block_fields(dir + "/fields.h5", u_dem);
        const double step = 0.25 * d_over_R, half = 0.7;
        std::vector<geometry::Station> stations;
        if (p_centre)
          stations = geometry::zone_stations(geom, *p_centre, c.stations);
        const auto dem_profiles =
          station_profiles(u_dem, blocks, stations, half, step);
        r["zone_width_over_d"] = widths_json(dem_profiles, d_over_R);
        r["profile_blocks"] = blocks.size();
        const auto write_profiles = [&](const std::string &source,
                                        const std::vector<StationProfile> &ps) {
          // a station's number: its place in its material's list of
          // zone_width_over_d
          long long in_material[3] = {0, 0, 0};
          for (std::size_t k = 0; k < ps.size(); ++k)
            {
              const unsigned int m = ps[k].station.material;
              const long long station = in_material[m]++;
              for (std::size_t i = 0; i < ps[k].mean.n.size(); ++i)
                if (ps[k].mean.u[i])
                  profiles.add_row(
                    {name, source, static_cast<long long>(m), station,
                     ps[k].station.s,
                   ps[k].mean.n[i] / d_over_R, *ps[k].mean.u[i],
                     i < ps[k].error.size() && ps[k].error[i] ?
                       CsvCell(*ps[k].error[i]) :
                       CsvCell(std::nan(""))});
            }
        };
        write_profiles("DEM", dem_profiles);

        json verdicts = json::array();
        const auto add = [&](json v) {
          verdicts.push_back(v);
          v["run"] = name;
          all_verdicts.push_back(v);
        };
        const double phi1 = get(s, "phi1_deg"), phi1e = get(s, "phi1_deg_err"),
                     phi2 = get(s, "phi2_deg"), phi2e = get(s, "phi2_deg_err"),
                     c1 = get(s, "centre_line_phi1_deg"),
                     c1e = get(s, "centre_line_phi1_deg_err"),
                     c2 = get(s, "centre_line_phi2_deg"),
                     c2e = get(s, "centre_line_phi2_deg_err");
        const bool oblique = alpha > 0. && crosses;
        const auto q_max = sin_ratio(phi1, phi1e, phi2, phi2e);
        const auto q_centre = sin_ratio(c1, c1e, c2, c2e);
        const double nan = std::nan("");
        r["centre_sin_ratio"] = num(oblique ? q_centre.first : nan);
        r["centre_sin_ratio_err"] = num(oblique ? q_centre.second : nan);
        r["largest_sin_ratio"] = num(oblique ? q_max.first : nan);
        r["largest_sin_ratio_err"] = num(oblique ? q_max.second : nan);
        {
          const double e = std::hypot(q_centre.second, ratio_I_err);
          r["centre_sin_ratio_vs_expected_sigmas"] =
            num(oblique && e > 0. ? (q_centre.first - ratio_I) / e : nan);
          r["centre_sin_ratio_vs_expected_percent"] =
            num(oblique ? 100. * (q_centre.first - ratio_I) / ratio_I : nan);
        }
        // the drift of the centre-line ratio across the window: the
        // least-squares line through the blocks' ratios (angles.csv, rows
        // after the window and its halves), its change from the first
        // block to the last, with the slope's standard error from the
        // residuals
        r["centre_sin_ratio_drift"] = nullptr;
        if (oblique && fs::is_regular_file(dir + "/angles.csv"))
          {
            const Table a = read_table(dir + "/angles.csv");
            const auto &p1 = a.at("centre_phi1_deg", dir + "/angles.csv"),
                       &p2 = a.at("centre_phi2_deg", dir + "/angles.csv");
            std::vector<double> q;
            for (std::size_t k = 3; k < a.rows; ++k)
              q.push_back(std::sin(rad(p1[k])) / std::sin(rad(p2[k])));
            const std::size_t n = q.size();
            bool finite = n >= 3;
            for (const double v : q)
              finite = finite && std::isfinite(v);
            if (finite)
              {
                double mx = 0.5 * (n - 1.), my = 0., sxx = 0., sxy = 0.;
                for (const double v : q)
                  my += v / n;
                for (std::size_t k = 0; k < n; ++k)
                  {
                    sxx += (k - mx) * (k - mx);
                    sxy += (k - mx) * (q[k] - my);
                  }
                const double slope = sxy / sxx;
                double rss = 0.;
                for (std::size_t k = 0; k < n; ++k)
                  {
                    const double e = q[k] - my - slope * (k - mx);
                    rss += e * e;
                  }
                const double slope_err = std::sqrt(rss / (n - 2.) / sxx);
                const double change = slope * (n - 1.), err = slope_err * (n - 1.);
                r["centre_sin_ratio_drift"] = {
                  {"blocks", n},
                  {"block_ratios", q},
                  {"change", change},
                  {"change_err", num(err)},
                  {"change_sigmas", num(err > 0. ? change / err : nan)}};
              }
          }
        if (oblique)
          {
            add(verdict(tol, "sin-ratio, centre line", q_centre.first,
                        q_centre.second, "Snell (calibrated, I_zone)", ratio_I,
                        ratio_I_err));
            add(verdict(tol, "sin-ratio, largest shear rate", q_max.first,
                        q_max.second, "Snell (calibrated, I_zone)", ratio_I,
                        ratio_I_err));
          }

        // the centre line against the interface fitted at the end: where
        // the zone crosses it, the angles to its normal (block errors from
        // the blocks' own crossings), against Snell's path for it
        r["interface_measured"] = nullptr;
        if (measured_geom && alpha > 0.)
          {
            const double ds = 0.25 * d_over_R;
            const auto all = centre_crossing(u_dem, *measured_geom, ds);
            std::vector<double> m1, m2;
            for (const auto &b : blocks)
              if (const auto x = centre_crossing(b, *measured_geom, ds))
                {
                  m1.push_back(x->phi1_deg);
                  m2.push_back(x->phi2_deg);
                }
            // an error where every block crosses; runs without block
            // fields take the errors of their angles on the nominal
            // interface (the same zone, on a line a degree or two away)
            const bool every = !blocks.empty() && m1.size() == blocks.size();
            const double e1m = every ? standard_error(m1) :
                               blocks.empty() ? c1e : nan,
                         e2m = every ? standard_error(m2) :
                               blocks.empty() ? c2e : nan;
            if (all)
              {
                const auto q = sin_ratio(all->phi1_deg, e1m, all->phi2_deg, e2m);
                const double e = std::hypot(q.second, ratio_I_err);
                const double x1 = measured_exact->phi1 ? deg(*measured_exact->phi1) : nan,
                             x2 = measured_exact->phi2 ? deg(*measured_exact->phi2) : nan;
                r["interface_measured"] = {
                  {"alpha_deg", deg(measured_geom->alpha())},
                  {"offset_over_R", measured_geom->offset()},
                  {"centre_point_over_R", point_json(all->point)},
                  {"centre_phi1_deg", all->phi1_deg},
                  {"centre_phi1_err", num(e1m)},
                  {"centre_phi2_deg", all->phi2_deg},
                  {"centre_phi2_err", num(e2m)},
                  {"centre_sin_ratio", num(q.first)},
                  {"centre_sin_ratio_err", num(q.second)},
                  {"centre_errors_from",
                   every ? "blocks" :
                   blocks.empty() ? "the centre line's angles on the nominal interface" :
                                    "none: a block does not cross"},
                  {"centre_sin_ratio_vs_expected_sigmas",
                   num(e > 0. ? (q.first - ratio_I) / e : nan)},
                  {"exact_phi1_deg", num(x1)},
                  {"exact_phi2_deg", num(x2)}};
                add(verdict(tol, "sin-ratio, centre line, measured interface",
                            q.first, q.second, "Snell (calibrated, I_zone)",
                            ratio_I, ratio_I_err));
                add(verdict(tol, "phi1, centre line, measured interface",
                            all->phi1_deg, e1m,
                            "Snell's path (calibrated, I_zone, measured interface)",
                            x1));
                add(verdict(tol, "phi2, centre line, measured interface",
                            all->phi2_deg, e2m,
                            "Snell's path (calibrated, I_zone, measured interface)",
                            x2));
              }
          }
        for (const unsigned int k : {1u, 2u})
          {
            const std::string m = std::to_string(k);
            const auto &lk = k == 1 ? law1 : law2;
            const double Ik = get(s, "zone_inertial" + m);
            add(verdict(tol, "zone friction, material " + m,
                        get(s, "zone_friction" + m),
                        get(s, "zone_friction" + m + "_err"),
                        "calibrated law at the zone's I", lk.evaluate(Ik),
                        lk.standard_error(Ik)));
          }

        json models = json::object();
        for (const std::string &model : c.models)
          {
            const std::string mdir = dir + "." + model;
            if (!fs::is_regular_file(mdir + "/summary.json"))
              continue;
            const json ms = read_json(mdir + "/summary.json");
            // the model's lengths: m for mu(I) (the run's R), R = 1 for
            // the quasi-static solve
            const double scale =
              ms.contains("scene") ? ms["scene"].value("radius", 1.) : 1.;
            json mj;
            mj["phi1_deg"] = num(get(ms, "largest_shear_rate_phi1_deg"));
            mj["phi2_deg"] = num(get(ms, "largest_shear_rate_phi2_deg"));
            mj["centre_phi1_deg"] = num(get(ms, "centre_line_phi1_deg"));
            mj["centre_phi2_deg"] = num(get(ms, "centre_line_phi2_deg"));
            mj["centre_sin_ratio"] =
              num(oblique ? std::sin(rad(get(ms, "centre_line_phi1_deg"))) /
                              std::sin(rad(get(ms, "centre_line_phi2_deg"))) :
                            nan);
            mj["largest_sin_ratio"] =
              num(oblique ?
                    std::sin(rad(get(ms, "largest_shear_rate_phi1_deg"))) /
                      std::sin(rad(get(ms, "largest_shear_rate_phi2_deg"))) :
                    nan);
            mj["reported_phi1_deg"] = num(get(ms, "phi1_deg"));
            mj["reported_phi2_deg"] = num(get(ms, "phi2_deg"));
            mj["refraction_point_over_R"] =
              point_json(point_of(ms, "largest_shear_rate_point", scale));
            mj["centre_point_over_R"] = point_json(point_of(ms, "zero_crossing", scale));
            mj["revision"] = ms.value("revision", "");
            mj["wall_seconds"] = num(get(ms, "wall_seconds"));
            mj["directory"] = fs::relative(mdir, report_dir).string();
            // grid.csv's shear rate is |grad u| R / V: times V / R_run t_i
            // gives the DEM's gamma_dot t_i
            mj["shear_rate_scale_ti"] =
              num(V / r_m * d * std::sqrt(c.dem.density / c.dem.pressure));
            std::vector<StationProfile> mp;
            if (fs::is_regular_file(mdir + "/grid.csv"))
              {
                mj["grid"] = fs::relative(mdir + "/grid.csv", report_dir).string();
                const Table g = read_table(mdir + "/grid.csv");
                mp = station_profiles(grid_field(g, mdir + "/grid.csv",
                                                 "u_over_V"),
                                      {}, stations, half, step);
              }
            else
              mj["grid"] = nullptr;
            mj["zone_width_over_d"] = widths_json(mp, d_over_R);
            const double rms = rms_difference(dem_profiles, mp);
            mj["velocity_rms_over_V"] = num(rms);
            write_profiles(model, mp);

            // the verdicts of this model
            const double m1 = get(ms, "largest_shear_rate_phi1_deg"),
                         m2 = get(ms, "largest_shear_rate_phi2_deg"),
                         mc1 = get(ms, "centre_line_phi1_deg"),
                         mc2 = get(ms, "centre_line_phi2_deg");
            if (oblique)
              {
                add(verdict(tol, "sin-ratio, centre line", q_centre.first,
                            q_centre.second, model,
                            std::sin(rad(mc1)) / std::sin(rad(mc2))));
                add(verdict(tol, "sin-ratio, largest shear rate", q_max.first,
                            q_max.second, model,
                            std::sin(rad(m1)) / std::sin(rad(m2))));
              }
            add(verdict(tol, "phi1, centre line", c1, c1e, model, mc1));
            add(verdict(tol, "phi2, centre line", c2, c2e, model, mc2));
            add(verdict(tol, "phi1, largest shear rate", phi1, phi1e, model, m1));
            add(verdict(tol, "phi2, largest shear rate", phi2, phi2e, model, m2));
            const auto model_centre = point_of(ms, "zero_crossing", scale);
            const auto model_max = point_of(ms, "largest_shear_rate_point", scale);
            if (p_centre && model_centre)
              add(verdict(tol, "refraction point s/R, centre line",
                          geom.interface_coordinate(*p_centre),
                          position_error(geom, *p_centre, rad(c1e)), model,
                          geom.interface_coordinate(*model_centre)));
            if (p_max && model_max)
              add(verdict(tol, "refraction point s/R, largest shear rate",
                          geom.interface_coordinate(*p_max),
                          position_error(geom, *p_max, rad(phi1e)), model,
                          geom.interface_coordinate(*model_max)));
            for (std::size_t k = 0; k < dem_profiles.size() && k < mp.size(); ++k)
              {
                std::ostringstream q;
                q.precision(2);
                q << std::fixed << "zone width / d, material "
                  << dem_profiles[k].station.material << ", s/R = "
                  << dem_profiles[k].station.s;
                const auto w = dem_profiles[k].width, we = dem_profiles[k].width_error;
                add(verdict(tol, q.str(), w ? *w / d_over_R : std::nan(""),
                            we ? *we / d_over_R : std::nan(""), model,
                            mp[k].width ? *mp[k].width / d_over_R : std::nan("")));
              }
            json v = verdict(tol, "velocity-profile RMS / V", 0., std::nan(""),
                             model, rms);
            v["pass"] = std::isfinite(rms) ? json(rms <= tol.velocity_rms) :
                                             json(nullptr);
            add(v);
            models[model] = mj;
          }
        r["models"] = models;
        r["verdicts"] = verdicts;
        runs.push_back(r);
      }
    report["runs"] = runs;
    report["comparisons"] = comparisons(c, runs);
    report["verdicts"] = all_verdicts;
    std::size_t passed = 0, failed = 0;
    for (const auto &v : all_verdicts)
      if (v["pass"].is_boolean())
        (v["pass"].get<bool>() ? passed : failed) += 1;
    report["verdicts_passed"] = passed;
    report["verdicts_failed"] = failed;
    report["verdicts_undecided"] = all_verdicts.size() - passed - failed;

    profiles.write(report_dir + "/profiles.csv");
    write_file_atomically(report_dir + "/report.json", report.dump(1) + "\n");
    return report;
  }
} // namespace shearzone::validation
