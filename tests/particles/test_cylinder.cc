// The split cylinder of `shearzone dem`: a tiny cylinder is
// compressed to its pressure by the wall's radial servo and sheared by the
// wall halves; the coarse-grained velocity goes from -V/2 below to +V/2
// above with the zone between, and the angles are measured.
#include <gtest/gtest.h>

#include <shearzone/common/errors.h>
#include <shearzone/geometry/split_cylinder.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/scene.h>

#include <deal.II/base/mpi.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  /**
   * mu_eff(mu, I) and its standard error from the calibration table, by
   * `shearzone calibrate --evaluate` (the table's one reader,
   * rheology::CalibrationTable::read, and CalibratedMaterial::evaluate /
   * standard_error: particles/ and its tests may not use rheology/,
   * README "Layout"). False if the executable is not built.
   */
  bool calibrated_friction(const double mu, const double I, double &value,
                           double &error)
  {
    const char *env = std::getenv("SHEARZONE_EXECUTABLE");
    const fs::path exe =
      env ? fs::path(env) :
            fs::read_symlink("/proc/self/exe").parent_path().parent_path() /
              "bin" / "shearzone";
    if (!fs::exists(exe))
      return false;
    std::ostringstream command;
    command.precision(17);
    command << exe << " calibrate --evaluate " SHEARZONE_SOURCE_DIR
                      "/results/calibration/mu_eff.csv --mu "
            << mu << " --inertial-number " << I << " 2>/dev/null";
    FILE *pipe = popen(command.str().c_str(), "r");
    if (!pipe)
      return false;
    std::string text;
    char buffer[512];
    while (fgets(buffer, sizeof buffer, pipe))
      text += buffer;
    EXPECT_EQ(pclose(pipe), 0) << command.str();
    // mu,inertial_number,mu_eff,standard_error,form,extrapolated
    std::stringstream in(text);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(header.rfind("mu,inertial_number,mu_eff,standard_error", 0), 0u)
      << text;
    std::stringstream fields(row);
    std::string field;
    std::vector<std::string> columns;
    while (std::getline(fields, field, ','))
      columns.push_back(field);
    if (columns.size() < 4)
      {
        ADD_FAILURE() << "calibrate --evaluate printed: " << text;
        return false;
      }
    value = std::stod(columns[2]);
    error = std::stod(columns[3]);
    return true;
  }

  /**
   * Snell's law of the zone (Unger 2007): sin phi1 / sin phi2 =
   * mu_eff2 / mu_eff1 with the calibrated frictions of the scene's
   * materials (mu = 0 and 0.5) at the zone's inertial number I_zone. The
   * centre line's ratio must lie within k = 3 combined standard errors:
   * the run's block errors of the two angles (propagated,
   * d ln(ratio) = cot phi1 d phi1 - cot phi2 d phi2, taken independent)
   * and the calibration's of the two frictions. Measured on the tiny run:
   * 1.959 +- 0.116 against 1.830 +- 0.016 (1.1 sigma). The bar is weak:
   * the tiny run's window has 2 blocks, so each angle's error has one
   * degree of freedom (the tiny cylinder is R = 25 r_min, L = 8 r_min);
   * 4 blocks need a window twice as long, about 20 s more, beyond this
   * test's budget, so the test keeps the tiny run's own errors.
   */
  void check_snell_against_calibration(const nlohmann::json &j)
  {
    const double I = j.at("I_zone").get<double>();
    double mu1, mu1_err, mu2, mu2_err;
    if (!calibrated_friction(0., I, mu1, mu1_err) ||
        !calibrated_friction(0.5, I, mu2, mu2_err))
      {
        std::cout << "shearzone is not built: Snell check not run\n";
        return;
      }
    const double d = M_PI / 180.;
    const double p1 = j.at("centre_line_phi1_deg").get<double>() * d,
                 p2 = j.at("centre_line_phi2_deg").get<double>() * d,
                 e1 = j.at("centre_line_phi1_deg_err").get<double>() * d,
                 e2 = j.at("centre_line_phi2_deg_err").get<double>() * d;
    ASSERT_TRUE(std::isfinite(e1) && e1 > 0.);
    ASSERT_TRUE(std::isfinite(e2) && e2 > 0.);
    const double ratio = std::sin(p1) / std::sin(p2);
    const double ratio_err =
      ratio * std::hypot(e1 / std::tan(p1), e2 / std::tan(p2));
    const double expected = mu2 / mu1;
    const double expected_err =
      expected * std::hypot(mu1_err / mu1, mu2_err / mu2);
    const double sigma = std::hypot(ratio_err, expected_err);
    std::cout << "centre-line sin ratio " << ratio << " +- " << ratio_err
              << ", calibrated mu_eff2/mu_eff1 at I_zone = " << I << ": "
              << mu2 << "/" << mu1 << " = " << expected << " +- "
              << expected_err << " (" << (ratio - expected) / sigma
              << " sigma)\n";
    EXPECT_GT(mu2, mu1);
    EXPECT_NEAR(ratio, expected, 3. * sigma);
  }

  /// A float64 dataset of @p file read whole, with its dimensions.
  std::vector<double> read_doubles(const hid_t file, const char *name,
                                   std::vector<hsize_t> &dims)
  {
    int rank = 0;
    if (H5LTget_dataset_ndims(file, name, &rank) < 0)
      {
        ADD_FAILURE() << "no dataset " << name;
        dims.clear();
        return {};
      }
    dims.assign(rank, 0);
    H5LTget_dataset_info(file, name, dims.data(), nullptr, nullptr);
    std::size_t n = 1;
    for (const hsize_t d : dims)
      n *= d;
    std::vector<double> v(n);
    EXPECT_GE(H5LTread_dataset_double(file, name, v.data()), 0) << name;
    return v;
  }

  /**
   * The refraction point and the centre-line point of summary.json: on the
   * interface line (a point of it, so within round-off, far below the grid
   * spacing), inside the disk, and giving phi1_deg, phi2_deg (the centre
   * line's angles) through SplitCylinder::angles_from_point; the geometry
   * in units of R from the summary's interface angle and offset.
   */
  void check_refraction_points(const nlohmann::json &j, const double spacing)
  {
    const shearzone::geometry::SplitCylinder geom(
      1., j.at("interface_angle_deg").get<double>() * M_PI / 180.,
      j.at("interface_offset_over_R").get<double>());
    const double deg = 180. / M_PI;
    const auto check = [&](const char *key, const char *phi1,
                           const char *phi2) {
      const auto x = j.at(key).get<std::array<double, 2>>();
      EXPECT_LT(std::fabs(geom.signed_distance(x)), 1e-6 * spacing) << key;
      EXPECT_LT(std::hypot(x[0], x[1]), 1.) << key;
      const auto a = geom.angles_from_point(x);
      EXPECT_NEAR(a[0] * deg, j.at(phi1).get<double>(), 1e-9) << key;
      EXPECT_NEAR(a[1] * deg, j.at(phi2).get<double>(), 1e-9) << key;
    };
    check("refraction_point_over_R", "phi1_deg", "phi2_deg");
    ASSERT_TRUE(j.at("centre_line_point_over_R").is_array());
    check("centre_line_point_over_R", "centre_line_phi1_deg",
          "centre_line_phi2_deg");
    // the block errors of the positions along the interface
    const double e = j.at("refraction_point_over_R_err").get<double>();
    EXPECT_TRUE(std::isfinite(e) && e >= 0.) << e;
    EXPECT_LT(e, 0.5);
    const auto &ec = j.at("centre_line_point_over_R_err");
    if (!ec.is_null())
      {
        EXPECT_TRUE(std::isfinite(ec.get<double>()) && ec.get<double>() >= 0.);
      }
  }

  /**
   * fields.h5 of the split cylinder @p dir: the node coordinates x, y equal
   * fields.csv's (row j nx + i); the blocks' u_over_V, shear_rate_ti and
   * volume_fraction are blocks x ny x nx, NaN alike where u is invalid,
   * their snapshots add up to the summary's samples; the window's sums are
   * the blocks' (each sample enters the window's grainer and its block's),
   * so the window's velocity is the blocks' weighted by their mass, n_b
   * phi_b (one density), to round-off, and the plain mean over blocks
   * differs from it by sum_b (w_b - 1/B)(u_b - mean) at most.
   */
  void check_field_file(const std::string &dir, const nlohmann::json &j,
                        double &spacing)
  {
    const hid_t f = H5Fopen((dir + "/fields.h5").c_str(), H5F_ACC_RDONLY,
                            H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_GE(H5LTget_attribute_double(f, "/", "spacing", &spacing), 0);
    std::vector<hsize_t> dims, dx, dy, db, dr, dp;
    const std::vector<double> u = read_doubles(f, "u_over_V", dims);
    const std::vector<double> x = read_doubles(f, "x", dx);
    const std::vector<double> y = read_doubles(f, "y", dy);
    const std::vector<double> ub = read_doubles(f, "blocks/u_over_V", db);
    const std::vector<double> rb = read_doubles(f, "blocks/shear_rate_ti", dr);
    const std::vector<double> pb =
      read_doubles(f, "blocks/volume_fraction", dp);
    ASSERT_EQ(dims.size(), 2u);
    const std::size_t ny = dims[0], nx = dims[1], nodes = nx * ny;
    ASSERT_EQ(dx, std::vector<hsize_t>{nx});
    ASSERT_EQ(dy, std::vector<hsize_t>{ny});
    ASSERT_EQ(db.size(), 3u);
    const std::size_t nb = db[0];
    // the tiny run's Blocks = 2
    EXPECT_EQ(nb, 2u);
    ASSERT_EQ(db, (std::vector<hsize_t>{nb, ny, nx}));
    ASSERT_EQ(dr, db);
    ASSERT_EQ(dp, db);
    int rank = 0;
    hsize_t n_counts = 0;
    ASSERT_GE(H5LTget_dataset_ndims(f, "blocks/snapshots", &rank), 0);
    ASSERT_EQ(rank, 1);
    H5LTget_dataset_info(f, "blocks/snapshots", &n_counts, nullptr, nullptr);
    ASSERT_EQ(n_counts, nb);
    std::vector<std::int64_t> counts(nb, 0);
    EXPECT_GE(H5LTread_dataset(f, "blocks/snapshots", H5T_NATIVE_INT64,
                               counts.data()), 0);
    char layout[256] = {};
    EXPECT_GE(H5LTget_attribute_string(f, "/", "layout", layout), 0);
    EXPECT_NE(std::string(layout).find("x fastest"), std::string::npos);
    H5Fclose(f);
    std::int64_t samples = 0;
    for (const auto c : counts)
      {
        EXPECT_GT(c, 0);
        samples += c;
      }
    EXPECT_EQ(samples, j.at("samples").get<std::int64_t>());

    // the coordinates of fields.csv's rows (10 digits)
    std::ifstream csv(dir + "/fields.csv");
    std::string line;
    std::getline(csv, line);
    std::size_t row = 0;
    while (std::getline(csv, line))
      {
        ASSERT_LT(row, nodes);
        std::stringstream s(line);
        double cx, cy;
        char c;
        s >> cx >> c >> cy;
        const double tol = 1e-9 * std::max(1., std::fabs(x[row % nx]));
        EXPECT_NEAR(cx, x[row % nx], tol) << row;
        EXPECT_NEAR(cy, y[row / nx], tol) << row;
        ++row;
      }
    EXPECT_EQ(row, nodes);

    std::size_t compared = 0;
    double worst_weighted = 0., worst_plain = 0.;
    for (std::size_t k = 0; k < nodes; ++k)
      {
        bool all_valid = std::isfinite(u[k]);
        for (std::size_t b = 0; b < nb; ++b)
          {
            const std::size_t kb = b * nodes + k;
            // the shear rate is undefined where the velocity is
            if (!std::isfinite(ub[kb]))
              {
                EXPECT_FALSE(std::isfinite(rb[kb])) << b << ' ' << k;
              }
            all_valid = all_valid && std::isfinite(ub[kb]);
          }
        if (!all_valid)
          continue;
        double mean = 0., weight = 0., weighted = 0.;
        for (std::size_t b = 0; b < nb; ++b)
          {
            const std::size_t kb = b * nodes + k;
            const double wb = counts[b] * pb[kb];
            mean += ub[kb] / nb;
            weight += wb;
            weighted += wb * ub[kb];
          }
        weighted /= weight;
        double bound = 0.;
        for (std::size_t b = 0; b < nb; ++b)
          {
            const std::size_t kb = b * nodes + k;
            bound += std::fabs(counts[b] * pb[kb] / weight - 1. / nb) *
                     std::fabs(ub[kb] - mean);
          }
        EXPECT_NEAR(weighted, u[k], 1e-12) << k;
        EXPECT_LE(std::fabs(mean - u[k]), bound + 1e-12) << k;
        worst_weighted = std::max(worst_weighted, std::fabs(weighted - u[k]));
        worst_plain = std::max(worst_plain, std::fabs(mean - u[k]));
        ++compared;
      }
    std::cout << compared << " nodes valid in the window and every block: "
              << "mass-weighted block mean - u_over_V at most "
              << worst_weighted << ", plain block mean - u_over_V at most "
              << worst_plain << "\n";
    EXPECT_GT(compared, nodes / 10);
  }
} // namespace

TEST(SplitCylinder, TinyCylinderShears)
{
  fs::remove_all("dem-cylinder-tiny");
  fs::remove("dem-cylinder-tiny.compressed");
  shearzone::particles::run_dem(SHEARZONE_SOURCE_DIR
                                "/tests/prm/dem_cylinder_tiny.prm");
  // the state at the end of the compression, for runs that share it
  ASSERT_TRUE(fs::exists("dem-cylinder-tiny.compressed"));
  std::ifstream in("dem-cylinder-tiny/summary.json");
  ASSERT_TRUE(in);
  nlohmann::json j;
  in >> j;
  // the radial servo holds the wall stress at p
  EXPECT_NEAR(j.at("sigma_rr_over_p").get<double>(), 1., 0.05);
  EXPECT_GT(j.at("R_over_Rmin").get<double>(), 15.);
  EXPECT_LT(j.at("R_over_Rmin").get<double>(), 35.);
  EXPECT_TRUE(j.at("zone_crosses_interface").get<bool>());
  for (const char *k : {"phi1_deg", "phi2_deg", "centre_line_phi1_deg",
                        "centre_line_phi2_deg", "I_zone"})
    EXPECT_TRUE(std::isfinite(j.at(k).get<double>())) << k;
  EXPECT_GT(j.at("I_zone").get<double>(), 0.);
  // material 1 (mu = 0, holding A) has the lower friction: the zone bends
  // towards the interface normal in material 2, phi1 > phi2 (measured
  // 39.2 +- 0.7 and 18.8 +- 1.1 deg by the centre line)
  EXPECT_GT(j.at("phi1_deg").get<double>(), j.at("phi2_deg").get<double>());
  EXPECT_GT(j.at("centre_line_phi1_deg").get<double>(),
            j.at("centre_line_phi2_deg").get<double>() +
              3. * std::hypot(j.at("centre_line_phi1_deg_err").get<double>(),
                              j.at("centre_line_phi2_deg_err").get<double>()));
  ASSERT_NO_FATAL_FAILURE(check_snell_against_calibration(j));
  // the stress in the zone: a normal stress of the order of p at the
  // refraction point, a local friction in each material between the
  // frictionless packing's and the largest quasi-static one measured
  // (results/calibration: 0.1 .. 0.36 at I -> 0, more at larger I)
  EXPECT_GT(j.at("normal_stress_at_refraction_point_over_p").get<double>(), 0.5);
  EXPECT_LT(j.at("normal_stress_at_refraction_point_over_p").get<double>(), 2.);
  for (const char *k : {"zone_friction1", "zone_friction2"})
    {
      EXPECT_GT(j.at(k).get<double>(), 0.05) << k;
      EXPECT_LT(j.at(k).get<double>(), 0.8) << k;
    }
  // the zone's local inertial numbers bracket the one at the refraction point
  // within a factor of three
  for (const char *k : {"zone_inertial1", "zone_inertial2"})
    {
      EXPECT_GT(j.at(k).get<double>(), j.at("I_zone").get<double>() / 3.) << k;
      EXPECT_LT(j.at(k).get<double>(), j.at("I_zone").get<double>() * 3.) << k;
    }
  // the halves of the window are reported; with its 2 blocks the tiny run
  // has no independent error for their test (null)
  for (const char *k : {"phi1_deg_first_half", "phi1_deg_second_half"})
    EXPECT_TRUE(std::isfinite(j.at("halves").at(k).get<double>())) << k;
  EXPECT_TRUE(j.at("halves").at("steady").is_null());
  // the fields for ParaView
  for (const char *file : {"fields.h5", "fields.xdmf", "snapshots.xdmf"})
    EXPECT_TRUE(fs::exists(std::string("dem-cylinder-tiny/") + file)) << file;
  // what a validation report reads: the block fields, the refraction points
  double spacing = 0.;
  ASSERT_NO_FATAL_FAILURE(check_field_file("dem-cylinder-tiny", j, spacing));
  EXPECT_GT(spacing, 0.);
  ASSERT_NO_FATAL_FAILURE(check_refraction_points(j, spacing));
  // the pictures (Fig. 1b, 1c analogues and the zone frictions): PNG files
  for (const char *file : {"spheres.png", "shear_rate.png", "friction.png"})
    {
      std::ifstream png(std::string("dem-cylinder-tiny/") + file,
                        std::ios::binary);
      char head[8] = {};
      png.read(head, 8);
      EXPECT_EQ(std::string(head, 8), std::string("\x89PNG\r\n\x1a\n", 8))
        << file;
    }
  // the coarse-grained axial velocity: the upper part moves with the upper
  // wall half, the lower with the lower one
  std::ifstream f("dem-cylinder-tiny/fields.csv");
  std::string line;
  std::getline(f, line);
  ASSERT_EQ(line, "x_over_R,y_over_R,u_over_V,shear_rate_ti,volume_fraction,"
                  "pressure_over_p,normal_stress_over_p,shear_stress_over_p,"
                  "friction,valid");
  double up = 0., down = 0., pressure = 0.;
  int n_up = 0, n_down = 0, n_inside = 0;
  while (std::getline(f, line))
    {
      std::stringstream s(line);
      double x, y, u, rate, phi, pr, sn, ss, mu, valid;
      char c;
      s >> x >> c >> y >> c >> u >> c >> rate >> c >> phi >> c >> pr >> c >>
        sn >> c >> ss >> c >> mu >> c >> valid;
      if (valid == 0. || x * x + y * y > 0.8 * 0.8)
        continue;
      pressure += pr, ++n_inside;
      if (y > 0.6)
        up += u, ++n_up;
      if (y < -0.6)
        down += u, ++n_down;
    }
  ASSERT_GT(n_up, 10);
  ASSERT_GT(n_down, 10);
  EXPECT_GT(up / n_up, 0.2);
  EXPECT_LT(down / n_down, -0.2);
  EXPECT_LE(up / n_up, 0.5 + 1e-9);
  EXPECT_GE(down / n_down, -0.5 - 1e-9);
  // the wall's radial stress p is carried through the packing
  EXPECT_GT(pressure / n_inside, 0.7);
  EXPECT_LT(pressure / n_inside, 1.3);

  // a restart from the last checkpoint (inside the averaging window)
  // finishes with bitwise the same fields and angles
  fs::remove_all("dem-cylinder-restart");
  std::ifstream prm_file(SHEARZONE_SOURCE_DIR "/tests/prm/dem_cylinder_tiny.prm");
  std::stringstream text;
  text << prm_file.rdbuf()
       << "subsection Output\n  set Directory = dem-cylinder-restart\n"
          "  set Restart file = dem-cylinder-tiny.checkpoint\n"
          "  set Checkpoint file = dem-cylinder-restart.checkpoint\nend\n";
  shearzone::particles::run_dem(text.str(), true);
  const auto slurp = [](const std::string &file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  for (const char *file : {"angles.csv", "fields.csv", "spheres.csv",
                           "timeseries.csv"})
    EXPECT_EQ(slurp(std::string("dem-cylinder-tiny/") + file),
              slurp(std::string("dem-cylinder-restart/") + file))
      << file;
  {
    const nlohmann::json r =
      nlohmann::json::parse(slurp("dem-cylinder-restart/summary.json"));
    for (const char *k : {"refraction_point_over_R", "centre_line_point_over_R",
                          "refraction_point_over_R_err"})
      EXPECT_EQ(r.at(k), j.at(k)) << k;
  }

  // another interface angle starts from the compressed state: its time
  // series holds the same compression, bitwise, and then shears
  fs::remove_all("dem-cylinder-alpha45");
  std::stringstream other;
  other << slurp(SHEARZONE_SOURCE_DIR "/tests/prm/dem_cylinder_tiny.prm")
        << "subsection Output\n  set Directory = dem-cylinder-alpha45\n"
           "  set Checkpoint file = dem-cylinder-alpha45.checkpoint\nend\n"
           "subsection Split cylinder\n  set Interface angle = 45\nend\n";
  shearzone::particles::run_dem(other.str(), true);
  const auto compression = [&](const std::string &dir) {
    std::stringstream in(slurp(dir + "/timeseries.csv")), out;
    std::string row;
    while (std::getline(in, row))
      if (row.find(",shear,") == std::string::npos)
        out << row << '\n';
    return out.str();
  };
  const std::string first = compression("dem-cylinder-tiny");
  EXPECT_GT(std::count(first.begin(), first.end(), '\n'), 10);
  EXPECT_EQ(first, compression("dem-cylinder-alpha45"));
  EXPECT_NE(slurp("dem-cylinder-tiny/angles.csv"),
            slurp("dem-cylinder-alpha45/angles.csv"));
  // the grid spans the compressed radius (plus the kernel) in both
  const auto first_x = [&](const std::string &dir) {
    std::stringstream in(slurp(dir + "/fields.csv"));
    std::string row;
    std::getline(in, row);
    std::getline(in, row);
    return std::stod(row.substr(0, row.find(',')));
  };
  EXPECT_NEAR(first_x("dem-cylinder-alpha45"), first_x("dem-cylinder-tiny"), 0.02);
  // other physics refuse the compressed state
  std::stringstream stiffer;
  stiffer << slurp(SHEARZONE_SOURCE_DIR "/tests/prm/dem_cylinder_tiny.prm")
          << "subsection Output\n  set Directory = dem-cylinder-stiffer\nend\n"
             "subsection Contact\n  set Normal stiffness = 200\nend\n";
  try
    {
      shearzone::particles::run_dem(stiffer.str(), true);
      ADD_FAILURE() << "a compressed state of other physics was accepted";
    }
  catch (const shearzone::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("dem-cylinder-tiny.compressed"),
                std::string::npos)
        << e.what();
    }
}

TEST(SplitCylinder, BadInput)
{
  const std::string base = "subsection Box\n  set Walls = split cylinder\nend\n"
                           "subsection Contact\n  set Friction = 0, 0.5\nend\n";
  const auto refused = [&](const std::string &extra, const std::string &word) {
    try
      {
        shearzone::particles::run_dem(base + extra, true);
      }
    catch (const shearzone::InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find(word), std::string::npos)
          << e.what();
        return;
      }
    ADD_FAILURE() << "accepted: " << extra;
  };
  refused("", "Pressure");
  refused("subsection Pressure control\n  set Pressure = 100\nend\n"
          "subsection Split cylinder\n  set Interface angle = 95\nend\n",
          "Interface angle");
  refused("subsection Pressure control\n  set Pressure = 100\nend\n"
          "subsection Split cylinder\n  set Grid spacing = 2\nend\n",
          "Grid spacing");
  // a servo faster than the packing answers would oscillate
  refused("subsection Pressure control\n  set Pressure = 100\n"
          "  set Servo rate = 1e7\nend\n",
          "Servo rate");
}

// The wall's roughness and the preparation: the lattice wall is equal
// spheres of r_max with their inner surface at R0 + r_min/2 all round,
// the default wall's radii and radial positions scatter; with its own
// materials placed first every sphere's material is the side of the
// interface it was placed on, by default all are material 0 until the
// shear starts. The hashes change only where the state does: the default
// compression is shared by every interface, the own-materials one is not.
TEST(SplitCylinder, WallRoughnessAndPreparation)
{
  using namespace shearzone::particles;
  const auto prm_of = [](const std::string &cyl) {
    return read_parameters(
      "subsection Particles\n  set Number = 400\n  set Minimum radius = 5e-4\n"
      "  set Radius ratio = 1.3\nend\n"
      "subsection Box\n  set Walls = split cylinder\nend\n"
      "subsection Contact\n  set Friction = 0, 0.5\nend\n"
      "subsection Pressure control\n  set Pressure = 100\nend\n"
      "subsection Split cylinder\n  set Length = 0.004\n" + cyl + "end\n",
      true);
  };
  const DemParameters random = prm_of(""),
                      lattice = prm_of("  set Wall roughness = lattice\n"),
                      own30 = prm_of("  set Preparation = own materials\n"),
                      own45 = prm_of("  set Preparation = own materials\n"
                                     "  set Interface angle = 45\n"),
                      default45 = prm_of("  set Interface angle = 45\n");
  const double rmin = 5e-4, rmax = 1.3 * rmin;
  const CylinderFrame fr = cylinder_frame(random);

  const Engine er = make_engine(random), el = make_engine(lattice);
  const Particles &pr = er.particles(), &pl = el.particles();
  ASSERT_EQ(pr.size(), pl.size());
  double r_lo = 1e9, r_hi = 0., d_lo = 1e9, d_hi = 0.;
  std::size_t n_wall = 0;
  for (std::size_t i = 0; i < pl.size(); ++i)
    {
      EXPECT_EQ(pr.group[i], pl.group[i]);
      if (pl.group[i] == 0)
        continue;
      ++n_wall;
      EXPECT_DOUBLE_EQ(pl.radius[i], rmax);
      EXPECT_NEAR(std::hypot(pl.x[i].x - fr.cx, pl.x[i].y - fr.cy) - pl.radius[i],
                  fr.radius + 0.5 * rmin, 1e-12);
      r_lo = std::min(r_lo, pr.radius[i]);
      r_hi = std::max(r_hi, pr.radius[i]);
      const double d = std::hypot(pr.x[i].x - fr.cx, pr.x[i].y - fr.cy);
      d_lo = std::min(d_lo, d);
      d_hi = std::max(d_hi, d);
    }
  EXPECT_GT(n_wall, 100u);
  EXPECT_GT(r_hi - r_lo, 0.2 * rmin);
  EXPECT_GT(d_hi - d_lo, 0.8 * rmin);

  const Engine eo = make_engine(own30);
  const shearzone::geometry::SplitCylinder geom(fr.radius, M_PI / 6., 0.);
  std::size_t n[2] = {0, 0};
  for (std::size_t i = 0; i < eo.particles().size(); ++i)
    {
      const auto &x = eo.particles().x[i];
      const unsigned int side = geom.material({{x.x - fr.cx, x.y - fr.cy}});
      EXPECT_EQ(eo.particles().material[i], side == 1 ? 0u : 1u);
      ++n[eo.particles().material[i]];
      EXPECT_EQ(pr.material[i], 0u);
    }
  EXPECT_GT(n[0], 150u);
  EXPECT_GT(n[1], 150u);

  EXPECT_EQ(random.compression_hash(), default45.compression_hash());
  EXPECT_NE(random.physics_hash(), default45.physics_hash());
  EXPECT_NE(random.compression_hash(), lattice.compression_hash());
  EXPECT_NE(random.compression_hash(), own30.compression_hash());
  EXPECT_NE(own30.compression_hash(), own45.compression_hash());
}
