// `shearzone run` with Rheology/Model = nonlocal: the summary's keys, the
// zone widths, the slow-flow limit (the width is set by A d and does not
// follow the wall speed, while the local mu(I) law's does), and the
// fluidity's decay into a rigid region at the cooperative length.
#include <gtest/gtest.h>

#include <deal.II/base/mpi.h>

#include <shearzone/common/errors.h>
#include <shearzone/continuum/nonlocal.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/continuum/run.h>
#include <shearzone/rheology/calibration_table.h>

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <iomanip>
#include <string>
#include <vector>

using namespace shearzone;
using namespace shearzone::continuum;

namespace
{
  /// Two mu(I) materials with frictions 0.1 and 0.37 at alpha = 30, R = 1,
  /// p = rho = 1, d = 0.05 R, A = 0.5; one adaptive cycle.
  const std::string scene = R"(
subsection Geometry
  set Radius = 1
  set Interface angle = 30
end
subsection Rheology
  set Model = nonlocal
end
subsection Loading
  set Pressure = 1
  set Wall speed = 1e-2
end
subsection Material 1
  set Static friction = 0.1
  set Friction increment = 0.2
  set Reference inertial number = 0.3
  set Grain diameter = 0.05
  set Grain density = 1
  set Nonlocal amplitude = 0.5
end
subsection Material 2
  set Static friction = 0.37
  set Friction increment = 0.23
  set Reference inertial number = 0.3
  set Grain diameter = 0.05
  set Grain density = 1
  set Nonlocal amplitude = 0.5
end
subsection Mesh refinement
  set Adaptive cycles = 1
  set Maximum cycles = 1
end
subsection Output
  set Verbosity = 0
end
)";

  nlohmann::json run(const std::vector<std::string> &overrides)
  {
    return run_scene(scene, MPI_COMM_WORLD, true, false, {}, overrides);
  }

  /// The widths of a summary's zone_width_over_d, material 1's stations
  /// first; fails the test where one is missing.
  std::vector<double> widths(const nlohmann::json &s)
  {
    std::vector<double> out;
    for (const char *m : {"material1", "material2"})
      for (const auto &station : s.at("zone_width_over_d").at(m))
        {
          EXPECT_TRUE(station.at("width").is_number()) << m;
          out.push_back(station.at("width").is_number() ?
                          station.at("width").get<double>() :
                          std::nan(""));
        }
    return out;
  }
} // namespace

// The nonlocal run writes the local model's keys, with the angles of the
// zone it computed (a finite-width zone refracted towards the normal in
// the frictional material, between the straight cut and the exact
// zero-width path), and its widths at three stations per material, a few
// grain diameters each and narrowing towards the cut points.
TEST(NonlocalRun, SummaryHasTheAnglesAndTheZoneWidths)
{
  const nlohmann::json s = run({});
  EXPECT_EQ(s.at("rheology"), "nonlocal");
  EXPECT_EQ(s.at("refraction_point_estimate"), "centre line");
  ASSERT_TRUE(s.at("zone_crosses_interface").get<bool>());
  for (const char *key : {"phi1_deg", "phi2_deg", "centre_line_phi1_deg",
                          "centre_line_phi2_deg", "largest_shear_rate_phi1_deg",
                          "largest_shear_rate_phi2_deg", "sin_ratio",
                          "dissipation"})
    EXPECT_TRUE(s.at(key).is_number()) << key;
  EXPECT_EQ(s.at("cycles").size(), 2u);
  const double phi1 = s.at("phi1_deg"), phi2 = s.at("phi2_deg");
  const double exact1 = s.at("exact").at("phi1_deg"),
               exact2 = s.at("exact").at("phi2_deg");
  // refracted: phi1 > phi2, and less than the zero-width path
  EXPECT_GT(phi1, phi2 + 10.);
  EXPECT_LT(phi1, exact1);
  EXPECT_GT(phi2, exact2);
  const auto w = widths(s);
  ASSERT_EQ(w.size(), 6u);
  for (const double x : w)
    {
      EXPECT_GT(x, 2.);
      EXPECT_LT(x, 12.);
    }
  // the outermost station of each material narrower than the innermost
  EXPECT_LT(w[2], w[0]);
  EXPECT_LT(w[5], w[3]);
  EXPECT_EQ(s.at("nonlocal").at("length_over_R")[0].get<double>(), 0.5 * 0.05);
}

// Slow flow: between V = 3e-3 and 1e-3 (the walls' inertial number d V /
// (R sqrt(p / rho)) 1.5e-4 to 5e-5) the nonlocal widths change by less
// than 3 % (measured: 0.6-1.4 %), the local mu(I) law's (four adaptive
// cycles) by more than 10 % (measured: 27-29 %, 1.1 to 0.8 d in
// material 1).
TEST(NonlocalRun, SlowFlowWidthDoesNotFollowTheWallSpeed)
{
  const auto fast = widths(run({"Loading/Wall speed=3e-3"})),
             slow = widths(run({"Loading/Wall speed=1e-3"}));
  ASSERT_EQ(fast.size(), slow.size());
  for (std::size_t k = 0; k < fast.size(); ++k)
    EXPECT_NEAR(slow[k] / fast[k], 1., 0.03) << "station " << k;

  const std::vector<std::string> local = {"Rheology/Model=mu(I)",
                                          "Mesh refinement/Adaptive cycles=4",
                                          "Mesh refinement/Maximum cycles=4"};
  auto with = [&](const std::string &v) {
    auto o = local;
    o.push_back("Loading/Wall speed=" + v);
    return o;
  };
  const nlohmann::json lf = run(with("3e-3")), ls = run(with("1e-3"));
  // the local zone: the widths at the middle stations of each material
  const auto &a = lf.at("zone_width_over_d"), &b = ls.at("zone_width_over_d");
  for (const char *m : {"material1", "material2"})
    {
      const auto &wa = a.at(m)[1].at("width"), &wb = b.at(m)[1].at("width");
      ASSERT_TRUE(wa.is_number() && wb.is_number()) << m;
      std::cout << m << ": local width " << wa.get<double>() << " -> "
                << wb.get<double>() << " d\n";
      EXPECT_LT(wb.get<double>() / wa.get<double>(), 0.9) << m;
    }
}

// The adaptive continuation (Nonlocal model/Continuation cell size): at d
// = 0.025 R (A d = 0.0125 R, a tenth of the coarse cells) in slow flow, the
// continuation from the unrefined R/8 mesh with the mesh refined between
// its steps and no adaptive cycle gives the centre line and the widths of
// the fixed-mesh continuation on R/16 followed by two adaptive cycles
// (measured: within 0.02 deg and 1 %).
TEST(NonlocalRun, AdaptiveContinuationGivesTheRefinedMeshAnswer)
{
  const std::vector<std::string> small = {
    "Material 1/Grain diameter=0.025", "Material 2/Grain diameter=0.025",
    "Loading/Wall speed=1e-3"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), small.begin(), small.end());
    return more;
  };
  const nlohmann::json fixed =
    run(with({"Mesh refinement/Initial refinements=1",
              "Mesh refinement/Adaptive cycles=2",
              "Mesh refinement/Maximum cycles=2"}));
  const nlohmann::json adaptive =
    run(with({"Nonlocal model/Continuation cell size=2",
              "Mesh refinement/Adaptive cycles=0",
              "Mesh refinement/Maximum cycles=0"}));
  EXPECT_GT(adaptive.at("nonlocal").at("continuation_finest_level").get<int>(), 1);
  EXPECT_EQ(fixed.at("nonlocal").at("continuation_finest_level").get<int>(), 1);
  for (const char *k : {"phi1_deg", "phi2_deg"})
    {
      std::cout << std::setprecision(6) << k << ": adaptive continuation "
                << adaptive.at(k).get<double>()
                << ", fixed mesh " << fixed.at(k).get<double>() << " deg\n";
      EXPECT_NEAR(adaptive.at(k).get<double>(), fixed.at(k).get<double>(), 0.05) << k;
    }
  const auto a = widths(adaptive), b = widths(fixed);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    {
      std::cout << "station " << k << ": widths " << a[k] << " / " << b[k] << " d\n";
      EXPECT_NEAR(a[k] / b[k], 1., 0.03) << "station " << k;
    }
}

// A calibrated material's amplitude comes from the calibration table
// where Nonlocal amplitude is left empty, and a value given overrides it.
// The nonlocal model refuses a table without one, naming the parameter;
// the local models do not need it.
TEST(NonlocalRun, CalibratedMaterialTakesItsAmplitudeFromTheTable)
{
  rheology::CalibrationTable t;
  for (const double mu : {0., 0.5})
    {
      rheology::CalibratedMaterial m;
      m.mu = mu;
      m.mu_i = {0.1 + mu / 2., 0.4 + mu / 2., 0.3};
      m.points = 4;
      t.materials.push_back(m);
    }
  t.materials[1].nonlocal_amplitude = 0.41;
  t.materials[1].nonlocal_amplitude_error = 0.02;
  t.materials[1].nonlocal_amplitude_runs = "C_alpha0";
  t.write("nonlocal-calibrated-table.csv");
  const std::string calibrated = R"(
subsection Calibration
  set Table = nonlocal-calibrated-table.csv
end
subsection Rheology
  set Model = nonlocal
end
subsection Material 1
  set Calibrated material = mu = 0
end
subsection Material 2
  set Calibrated material = mu = 0.5
end
)";
  const auto read = [&](const std::vector<std::string> &overrides) {
    dealii::ParameterHandler prm;
    RunParameters p;
    read_parameters(calibrated, prm, p, true, overrides);
    return p;
  };
  const RunParameters p = read({"Material 1/Nonlocal amplitude=0.6"});
  EXPECT_EQ(p.material[0].nonlocal_amplitude, 0.6);
  EXPECT_EQ(p.material[1].nonlocal_amplitude, 0.41);
  EXPECT_EQ(read({"Material 1/Nonlocal amplitude=0.6",
                  "Material 2/Nonlocal amplitude=0.5"})
              .material[1]
              .nonlocal_amplitude,
            0.5);
  try
    {
      read({});
      FAIL() << "no error for mu = 0, which has no amplitude";
    }
  catch (const InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("'Nonlocal amplitude' in subsection 'Material 1'"),
                std::string::npos) << what;
      EXPECT_NE(what.find("shearzone calibrate"), std::string::npos) << what;
    }
  EXPECT_NO_THROW(read({"Rheology/Model=mu(I)"}));
  EXPECT_THROW(read({"Material 1/Nonlocal amplitude=0.6 0.7"}), InputError);
}

// Newton's linear systems by GMRES with the field-split BoomerAMG
// preconditioner give MUMPS's answer: the same Newton iterates to the
// linear solve's accuracy (relative residual 1e-10), so the angles and
// widths agree far below their discretisation errors.
TEST(NonlocalRun, IterativeLinearSolverGivesTheDirectAnswer)
{
  const nlohmann::json direct = run({}),
                       amg = run({"Nonlocal model/Linear solver=gmres-amg"});
  EXPECT_EQ(direct.at("nonlocal").at("linear_solver"), "direct");
  EXPECT_EQ(direct.at("nonlocal").at("linear_iterations"), 0);
  EXPECT_EQ(amg.at("nonlocal").at("linear_solver"), "gmres-amg");
  EXPECT_GT(amg.at("nonlocal").at("linear_iterations").get<int>(), 0);
  EXPECT_EQ(direct.at("cells"), amg.at("cells"));
  for (const char *key : {"phi1_deg", "phi2_deg"})
    EXPECT_NEAR(direct.at(key).get<double>(), amg.at(key).get<double>(), 1e-6)
      << key;
  const auto wd = widths(direct), wa = widths(amg);
  ASSERT_EQ(wd.size(), wa.size());
  for (std::size_t k = 0; k < wd.size(); ++k)
    EXPECT_NEAR(wd[k], wa[k], 1e-6 * wd[k]) << "station " << k;
}

// Bad input: a material without rate dependence cannot give a local
// fluidity, and the error names the parameter.
TEST(NonlocalRun, RateIndependentMaterialIsRefused)
{
  try
    {
      run({"Material 2/Friction increment=0"});
      FAIL() << "no error";
    }
  catch (const InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("Friction increment"), std::string::npos) << what;
      EXPECT_NE(what.find("Material 2"), std::string::npos) << what;
    }
}

// In a rigid region the fluidity decays like exp(-x / xi), xi = A d /
// sqrt(mu_s - mu): both cut points in material 1 (alpha = 80 deg, the
// interface 0.5 R below the axis), material 2 a rigid segment of static
// friction 3 (so that mu << mu_s there and xi hardly varies), A d = 0.1 R.
// Along the interface's normal through its midpoint, 0.1 to 0.3 R into
// material 2 (1.7 to 5 decay lengths; the wall 0.2 R or more beyond),
// -d ln g / dn against sqrt(mu_s - mu) / (A d) with the local mu = |grad
// psi| (both by central differences of point values). Measured (Q2, R/8
// refined twice): within 0.35 % at each of the five distances, where g
// falls from 0.043 to 0.0016; checked to 1 %.
TEST(NonlocalRun, FluidityDecaysIntoARigidRegionAtTheCooperativeLength)
{
  const auto material = [](const double mu_s, const double length) {
    NonlocalMaterial m;
    rheology::MuI law;
    law.mu_s = mu_s;
    law.mu_2 = mu_s + 0.3;
    law.I_0 = 0.3;
    m.law = law;
    m.length = length;
    m.kappa = 0.05;
    return m;
  };
  const double alpha = 80. * M_PI / 180., c = 0.5, l2 = 0.1, mu_s2 = 3.;
  NonlocalSolver s(geometry::SplitCylinder(1., alpha, c),
                   {material(0.3, 0.05), material(mu_s2, l2)},
                   NonlocalRegularisation(), 2, MPI_COMM_WORLD);
  s.make_mesh(0.125, 2);
  s.setup_system(false, 1.);
  s.set_amplitude_factor(4.);
  s.initialise();
  s.solve_continuation(4., 0.5, 1e-10);
  const dealii::Tensor<1, 2> n({std::cos(alpha), -std::sin(alpha)});
  const dealii::Point<2> p0(c * n);
  const double h = 0.005;
  const auto g = [&](const double t) { return s.point_value(p0 + t * n)[2]; };
  const auto mu = [&](const double t) {
    const dealii::Point<2> x = p0 + t * n;
    const dealii::Tensor<1, 2> ex({h, 0.}), ey({0., h});
    const double dx = s.point_value(x + ex)[1] - s.point_value(x - ex)[1],
                 dy = s.point_value(x + ey)[1] - s.point_value(x - ey)[1];
    return std::hypot(dx, dy) / (2. * h);
  };
  for (const double t : {0.1, 0.15, 0.2, 0.25, 0.3})
    {
      const double rate = -(std::log(g(t + h)) - std::log(g(t - h))) / (2. * h);
      const double m = mu(t), expected = std::sqrt(mu_s2 - m) / l2;
      std::cout << "n = " << t << ": g = " << g(t) << ", mu = " << m
                << ", -d ln g / dn = " << rate << ", sqrt(mu_s - mu) / (A d) = "
                << expected << " (" << 100. * (rate / expected - 1.) << " %)\n";
      EXPECT_GT(g(t), 0.);
      EXPECT_NEAR(rate / expected, 1., 0.01) << "n = " << t;
    }
}

// A nonlocal run on several processes gives the summary of one: the
// scene above on all processes and by each alone, the angles of both
// points, the dissipation and the widths to round-off and Newton's
// tolerance (measured on system_a_nonlocal.prm: within 1e-13 deg).
TEST(Mpi, NonlocalRunOfSeveralProcessesIsThatOfOne)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) < 2)
    GTEST_SKIP() << "run with mpirun -np 2";
  const nlohmann::json all = run_scene(scene, MPI_COMM_WORLD, true, false),
                       one = run_scene(scene, MPI_COMM_SELF, true, false);
  EXPECT_EQ(all.at("processes"), dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD));
  EXPECT_EQ(one.at("processes"), 1);
  EXPECT_EQ(all.at("cells"), one.at("cells"));
  for (const char *key : {"phi1_deg", "phi2_deg", "largest_shear_rate_phi1_deg",
                          "largest_shear_rate_phi2_deg"})
    EXPECT_NEAR(all.at(key).get<double>(), one.at(key).get<double>(), 1e-8) << key;
  EXPECT_NEAR(all.at("dissipation").get<double>() / one.at("dissipation").get<double>(),
              1., 1e-10);
  const auto wa = widths(all), wo = widths(one);
  ASSERT_EQ(wa.size(), wo.size());
  for (std::size_t k = 0; k < wa.size(); ++k)
    EXPECT_NEAR(wa[k], wo[k], 1e-8) << "station " << k;
}

// The iterative linear solver on several processes: the field split of a
// distributed matrix gives the one-process answer.
TEST(Mpi, NonlocalIterativeSolverOfSeveralProcessesIsThatOfOne)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) < 2)
    GTEST_SKIP() << "run with mpirun -np 2";
  const std::vector<std::string> amg = {"Nonlocal model/Linear solver=gmres-amg"};
  const nlohmann::json all = run_scene(scene, MPI_COMM_WORLD, true, false, {}, amg),
                       one = run_scene(scene, MPI_COMM_SELF, true, false, {}, amg);
  EXPECT_EQ(all.at("cells"), one.at("cells"));
  EXPECT_GT(all.at("nonlocal").at("linear_iterations").get<int>(), 0);
  for (const char *key : {"phi1_deg", "phi2_deg"})
    EXPECT_NEAR(all.at(key).get<double>(), one.at(key).get<double>(), 1e-6) << key;
}
