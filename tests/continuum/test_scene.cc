// Regression runs of real parameter files, bad input, failure reporting and
// MPI consistency.
#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>
#include <shearzone/continuum/output.h>
#include <shearzone/continuum/run.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

using namespace shearzone;
using namespace shearzone::continuum;
namespace fs = std::filesystem;

namespace
{
  std::string read_file(const std::string &name)
  {
    std::ifstream in(name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::string default_scene()
  {
    return read_file(SHEARZONE_SOURCE_DIR "/continuum/scenes/default.prm");
  }

  /// A fresh directory name under the system's temporary directory.
  std::string scratch(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("shearzone-test-" + name);
    fs::remove_all(p);
    fs::remove_all(p.string() + ".partial");
    return p.string();
  }

  /// Exactly two refinement cycles, quiet.
  const std::string two_fixed_cycles = R"(
subsection Mesh refinement
  set Adaptive cycles = 2
  set Target angle accuracy = 0
end
subsection Output
  set Verbosity = 0
end
)";

  /// The larger change of phi1 and phi2 (deg) from cycle k - 1 to cycle k
  /// of a summary's cycles, for the estimate with key prefix @p prefix
  /// ("" for the reported angles); NaN where either cycle has none.
  double angle_change(const nlohmann::json &cycles,
                      const std::size_t k,
                      const std::string &prefix = "")
  {
    const auto &a = cycles[k], &b = cycles[k - 1];
    if (!a[prefix + "phi1_deg"].is_number() ||
        !b[prefix + "phi1_deg"].is_number())
      return std::numeric_limits<double>::quiet_NaN();
    return std::max(std::abs(a[prefix + "phi1_deg"].get<double>() -
                             b[prefix + "phi1_deg"].get<double>()),
                    std::abs(a[prefix + "phi2_deg"].get<double>() -
                             b[prefix + "phi2_deg"].get<double>()));
  }

  std::string with_output(const std::string &text, const std::string &dir)
  {
    return text + "\nsubsection Output\n  set Directory = " + dir +
           "\n  set Verbosity = 0\nend\n";
  }
} // namespace

TEST(Regression, DefaultSceneAnglesAndOutputDirectory)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const std::string dir = scratch("default");
  const auto s = run_scene(with_output(default_scene(), dir), MPI_COMM_WORLD,
                           true);
  // exact: phi1 = 43.943, phi2 = 10.810 deg (physics.md)
  EXPECT_NEAR(s["exact"]["phi1_deg"].get<double>(), 43.943, 1e-3);
  EXPECT_NEAR(s["exact"]["phi2_deg"].get<double>(), 10.810, 1e-3);
  // the default settings refine until the estimated uncertainty of the
  // angles is below 0.05 deg (measured errors 0.010 and 0.019 deg after 4
  // cycles, the extrapolated centre line)
  ASSERT_TRUE(s["angle_uncertainty_deg"].is_number());
  EXPECT_LE(s["angle_uncertainty_deg"].get<double>(), 0.05);
  // each cycle's uncertainty: the change of the reported angles since the
  // cycle before, or a quarter of that cycle's change or of the centre
  // line's change since the cycle before, whichever is largest
  {
    const auto &c = s["cycles"];
    ASSERT_GE(c.size(), 5u);
    unsigned int checked = 0;
    for (std::size_t k = 2; k < c.size(); ++k)
      if (std::isfinite(angle_change(c, k, "extrapolated_")) &&
          std::isfinite(angle_change(c, k - 1, "extrapolated_")))
        {
          EXPECT_NEAR(c[k]["angle_uncertainty_deg"].get<double>(),
                      std::max({angle_change(c, k, "extrapolated_"),
                                0.25 * angle_change(c, k - 1, "extrapolated_"),
                                0.25 * angle_change(c, k, "centre_line_")}),
                      1e-9)
            << "cycle " << k;
          ++checked;
        }
    EXPECT_GE(checked, 2u);
  }
  EXPECT_NEAR(s["phi1_deg"].get<double>(), 43.943, 0.05);
  EXPECT_NEAR(s["phi2_deg"].get<double>(), 10.810, 0.05);
  // README.md's figures of the default scene: 43.953 / 10.791 deg reported,
  // 43.971 / 10.758 deg by the largest shear rate (to their last digit)
  EXPECT_NEAR(s["phi1_deg"].get<double>(), 43.953, 5e-4);
  EXPECT_NEAR(s["phi2_deg"].get<double>(), 10.791, 5e-4);
  EXPECT_NEAR(s["largest_shear_rate_phi1_deg"].get<double>(), 43.971, 5e-4);
  EXPECT_NEAR(s["largest_shear_rate_phi2_deg"].get<double>(), 10.758, 5e-4);
  EXPECT_NEAR(s["errors"]["dissipation_relative"].get<double>(), 0., 0.01);
  for (const char *f : {"summary.json", "parameters.prm", "revision.txt",
                        "solution_00.pvtu", "solution_00.0.vtu", "cells.csv"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(dir + ".partial"));
  // the complete parameters written out are themselves a valid input that
  // names the same scene
  dealii::ParameterHandler prm;
  RunParameters p;
  read_parameters(dir + "/parameters.prm", prm, p);
  EXPECT_DOUBLE_EQ(p.geometry.interface_angle_deg, 30.);
  EXPECT_DOUBLE_EQ(p.material[1].law.static_friction(), 0.37);
}

TEST(SceneFiles, EveryContinuumSceneFileIsValidInput)
{
  // the scene files users are pointed to parse and pass the checks (the
  // default one also runs, above); default_q3.prm names what it promises.
  // From the repository root, as the README runs them (the calibrated
  // scenes name their table relative to it).
  const fs::path cwd = fs::current_path();
  fs::current_path(SHEARZONE_SOURCE_DIR);
  unsigned int n = 0;
  for (const auto &f :
       fs::directory_iterator(SHEARZONE_SOURCE_DIR "/continuum/scenes"))
    if (f.path().extension() == ".prm")
      {
        SCOPED_TRACE(f.path().string());
        dealii::ParameterHandler prm;
        RunParameters p;
        EXPECT_NO_THROW(read_parameters(f.path().string(), prm, p));
        if (f.path().filename() == "default_q3.prm")
          {
            EXPECT_EQ(p.refinement.polynomial_degree, 3u);
            EXPECT_EQ(p.refinement.refraction_point_estimate, "centre line");
          }
        ++n;
      }
  fs::current_path(cwd);
  EXPECT_GE(n, 4u);
}

TEST(Regression, DefaultQ3SceneIsWithinHalfAThousandthOfADegree)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // README.md's figures: about 0.0003 deg and 5e-6 R from the exact
  // answer (0.00017 / -0.00032 deg and 5.0e-6 R); the default Q2 at the
  // same 6 cycles is 0.0026 / -0.0048 deg off
  const auto s = run_scene(
    read_file(SHEARZONE_SOURCE_DIR "/continuum/scenes/default_q3.prm") +
      "\nsubsection Output\n  set Verbosity = 0\nend\n",
    MPI_COMM_WORLD, true, false);
  EXPECT_EQ(s["refraction_point_estimate"], "centre line");
  EXPECT_NEAR(s["errors"]["phi1_deg"].get<double>(), 0., 5e-4);
  EXPECT_NEAR(s["errors"]["phi2_deg"].get<double>(), 0., 5e-4);
  EXPECT_LT(s["errors"]["refraction_point_over_R"].get<double>(), 1e-5);
}

namespace
{
  /// The rows of a comma-separated table, '#' comment lines left out.
  std::vector<std::vector<std::string>> csv_rows(const std::string &text)
  {
    std::istringstream in(text);
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#')
        {
          std::vector<std::string> cols;
          std::stringstream ls(line);
          for (std::string c; std::getline(ls, c, ',');)
            cols.push_back(c);
          rows.push_back(cols);
        }
    return rows;
  }

  nlohmann::json run_offset_scene(double alpha, double c, double mu1,
                                  double mu2)
  {
    std::ostringstream text;
    text << "subsection Geometry\n set Interface angle = " << alpha
         << "\n set Interface offset = " << c
         << "\nend\nsubsection Material 1\n set Static friction = " << mu1
         << "\nend\nsubsection Material 2\n set Static friction = " << mu2
         << "\nend\nsubsection Output\n set Verbosity = 0\nend\n";
    return run_scene(text.str(), MPI_COMM_WORLD, true, false);
  }
} // namespace

TEST(Regression, ZoneThatMissesTheInterface)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // both cut points in material 1, which is the weaker: the straight cut
  const auto s = run_offset_scene(30, 0.9, 0.1, 0.37);
  EXPECT_EQ(s["exact"]["path"], "straight");
  EXPECT_FALSE(s["zone_crosses_interface"].get<bool>());
  EXPECT_TRUE(s["phi1_deg"].is_null());
  // measured: +0.43 %
  EXPECT_NEAR(s["errors"]["dissipation_relative"].get<double>(), 0., 0.01);
}

TEST(Regression, ZoneAlongTheInterface)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // both cut points in material 1, material 2 much weaker: the zone runs
  // along the interface; only the dissipation identifies the path
  const auto s = run_offset_scene(60, 0.7, 0.5, 0.1);
  EXPECT_EQ(s["exact"]["path"], "along_interface");
  // measured: +0.52 %; the straight cut would cost 14.8 % more
  EXPECT_NEAR(s["errors"]["dissipation_relative"].get<double>(), 0., 0.01);
}

TEST(Study, RefinementTableHasOneRowPerCycleAndTheZoneConverges)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const std::string text =
    default_scene() + "\nsubsection Mesh refinement\n set Adaptive cycles "
                      "= 3\n set Target angle accuracy = 0\nend\n"
                      "subsection Output\n set Verbosity = 0\nend\n";
  const auto summary = run_scene(text, MPI_COMM_WORLD, true, false);
  const auto rows = csv_rows(refinement_table(summary));
  ASSERT_EQ(rows.size(), 5u); // header and cycles 0..3
  const auto col = [&](const std::string &name) {
    return std::find(rows[0].begin(), rows[0].end(), name) - rows[0].begin();
  };
  const auto l1 = col("u_l1_error"), rate = col("rate_u_l1_error");
  ASSERT_LT(l1, rows[0].size());
  // The L1 error of u falls with every cycle (measured: 0.101, 0.073,
  // 0.055, 0.043). The observed rates (0.58, 0.42, 0.39) fall towards the
  // plateau that the regularised zone's finite width sets with the default
  // eps (results/continuum-refinement-study); only the decrease is asserted.
  for (std::size_t k = 2; k < rows.size(); ++k)
    {
      EXPECT_LT(std::stod(rows[k][l1]), std::stod(rows[k - 1][l1]));
      EXPECT_GT(std::stod(rows[k][rate]), 0.);
    }
}

TEST(Study, FittedRateIsTheSlopeOverTheLastHalfOfTheCycles)
{
  // Eight cycles with h halving: the refraction point error falls as h,
  // the centre line's as 3 h^1.5 times 1.3 and 1/1.3 in turn (the scatter
  // of cycle-to-cycle rates seen at small fractions of a cell), L1 stays
  // flat, the dissipation error is zero on one cycle and missing on
  // another.
  nlohmann::json s;
  s["revision"] = "test";
  s["rheology"] = "quasi-static";
  s["cycles"] = nlohmann::json::array();
  for (int k = 0; k < 8; ++k)
    {
      const double h = 0.1 / std::pow(2., k);
      nlohmann::json e = {{"refraction_point_over_R", 2. * h},
                          {"zero_crossing_over_R",
                           3. * std::pow(h, 1.5) * (k % 2 ? 1.3 : 1. / 1.3)},
                          {"largest_shear_rate_point_over_R", 1e-3},
                          {"u_l1", -5e-3 * h}};
      if (k == 5)
        e["dissipation_relative"] = 0.;
      else if (k != 6)
        e["dissipation_relative"] = h * h;
      s["cycles"].push_back({{"cycle", k}, {"min_cell_size", h}, {"errors", e}});
    }
  std::map<std::string, std::vector<std::string>> rows;
  for (const auto &cols : csv_rows(fitted_rates(s)))
    rows[cols[0]] = cols;
  ASSERT_EQ(rows.count("quantity"), 1u);
  // (written with 6 significant digits)
  const auto rate = [&](const std::string &q) { return std::stod(rows.at(q)[4]); };
  // cycles 4 to 7 of 0 to 7
  EXPECT_EQ(rows.at("refraction_point_error")[1], "4");
  EXPECT_EQ(rows.at("refraction_point_error")[2], "7");
  EXPECT_EQ(rows.at("refraction_point_error")[3], "4");
  EXPECT_NEAR(rate("refraction_point_error"), 1., 1e-5);
  EXPECT_NEAR(std::stod(rows.at("refraction_point_error")[5]), 2. * 0.1 / 128, 1e-5);
  // alternating +-log(1.3) over four points shifts the slope by
  // -0.4 log(1.3) / log(2) = -0.151
  EXPECT_NEAR(rate("zero_crossing_error"), 1.5 - 0.4 * std::log(1.3) / std::log(2.), 1e-5);
  EXPECT_NEAR(rate("largest_shear_rate_point_error"), 0., 1e-5);
  // errors are taken as magnitudes
  EXPECT_NEAR(rate("u_l1_error"), 1., 1e-5);
  // the zero and the missing error are left out: cycles 4 and 7
  EXPECT_EQ(rows.at("dissipation_error")[3], "2");
  EXPECT_NEAR(rate("dissipation_error"), 2., 1e-5);
}

TEST(Bench, TimeToGoFollowsEachFamilysGrowth)
{
  const std::vector<std::string> f = {"a", "b", "b", "b", "b", "c", "a"};
  EXPECT_TRUE(std::isnan(bench_time_to_go(f, {})));
  // after "a" (1 s): each "b" is unseen, then doubles; "c" the mean; the
  // last "a" twice the first
  EXPECT_NEAR(bench_time_to_go(f, {1.}), 1. + 2. + 4. + 8. + 1. + 2., 1e-12);
  // "b" grew 3 times from 2 to 6 s: then 18 and 54; the mean of the
  // three done is 3 s for "c"; "a" twice its 1 s
  EXPECT_NEAR(bench_time_to_go(f, {1., 2., 6.}), 18. + 54. + 3. + 2., 1e-12);
  // a growth above 10 is taken as 10 (b: 1 to 50 s, then 500 and 5000),
  // one below 1 as 1 (b: 10 to 5 s, then 5 and 5)
  EXPECT_NEAR(bench_time_to_go(f, {1., 1., 50.}), 500. + 5000. + 52. / 3 + 2.,
              1e-9);
  EXPECT_NEAR(bench_time_to_go(f, {1., 10., 5.}), 5. + 5. + 16. / 3 + 2., 1e-9);
  EXPECT_NEAR(bench_time_to_go(f, std::vector<double>(7, 1.)), 0., 1e-12);
}

TEST(Mpi, TwoProcessesGiveTheAnglesOfOne)
{
  const unsigned int n = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  if (n < 2)
    GTEST_SKIP() << "run with mpirun -np 2";
  // a fixed number of cycles (no stopping on the estimated accuracy, which
  // could end the two runs at different cycles)
  const std::string text =
    default_scene() +
    "\nsubsection Mesh refinement\n  set Target angle accuracy = 0\nend\n"
    "subsection Output\n  set Verbosity = 0\nend\n";
  const auto parallel = run_scene(text, MPI_COMM_WORLD, true, false);
  EXPECT_EQ(parallel["processes"].get<unsigned int>(), n);
  // every process solves the same scene alone, too
  const auto serial = run_scene(text, MPI_COMM_SELF, true, false);
  EXPECT_EQ(serial["processes"].get<unsigned int>(), 1u);
  // The same mesh and the same answer, to the round-off of the parallel
  // linear algebra (about 1e-9 deg; it varies from run to run).
  EXPECT_EQ(parallel["cells"].get<unsigned int>(),
            serial["cells"].get<unsigned int>());
  EXPECT_NEAR(parallel["phi1_deg"].get<double>(),
              serial["phi1_deg"].get<double>(), 1e-6);
  EXPECT_NEAR(parallel["phi2_deg"].get<double>(),
              serial["phi2_deg"].get<double>(), 1e-6);
}

struct BadCase
{
  std::string name, text, must_mention;
};

class BadInput : public ::testing::TestWithParam<BadCase>
{};

TEST_P(BadInput, StopsBeforeComputingAndNamesTheParameter)
{
  const BadCase &c = GetParam();
  const std::string dir = scratch("bad-" + c.name);
  try
    {
      // the case's own text comes last, so that it may set the directory
      run_scene("subsection Output\n  set Directory = " + dir + "\nend\n" +
                  c.text,
                MPI_COMM_WORLD,
                true);
      ADD_FAILURE() << "no error for " << c.name;
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find(c.must_mention), std::string::npos)
        << e.what();
    }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir + ".partial"));
}

INSTANTIATE_TEST_SUITE_P(
  Cases,
  BadInput,
  ::testing::Values(
    BadCase{"malformed", "subsection Geometry\n  set Radius 1\nend\n",
            "set Radius 1"},
    BadCase{"unknown", "subsection Geometry\n  set Radios = 1\nend\n",
            "Radios"},
    BadCase{"unknown_section", "subsection Geometri\nend\n", "Geometri"},
    BadCase{"alpha_90", "subsection Geometry\n set Interface angle = 90\nend",
            "Interface angle"},
    BadCase{"alpha_negative",
            "subsection Geometry\n set Interface angle = -5\nend",
            "Interface angle"},
    BadCase{"offset_R", "subsection Geometry\n set Interface offset = 1\nend",
            "Interface offset"},
    BadCase{"offset_beyond",
            "subsection Geometry\n set Radius = 2\n set Interface offset = "
            "-2.5\nend",
            "Interface offset"},
    BadCase{"friction_negative",
            "subsection Material 2\n set Static friction = -0.1\nend",
            "Static friction"},
    BadCase{"radius_zero", "subsection Geometry\n set Radius = 0\nend",
            "Radius"},
    BadCase{"pressure_zero", "subsection Loading\n set Pressure = 0\nend",
            "Pressure"},
    BadCase{"eps_zero",
            "subsection Nonlinear solver\n set Final regularisation = 0\nend",
            "Final regularisation"},
    BadCase{"eps_negative",
            "subsection Nonlinear solver\n set Initial regularisation = "
            "-1\nend",
            "Initial regularisation"},
    BadCase{"directory_parent",
            "subsection Output\n set Directory = results/..\nend", "Directory"},
    BadCase{"not_a_number",
            "subsection Material 1\n set Static friction = abc\nend",
            "Static friction"}),
  [](const auto &info) { return info.param.name; });

TEST(Failure, UnwritableOutputIsReported)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const std::string text =
    default_scene() +
    "\nsubsection Mesh refinement\n set Adaptive cycles = 0\nend\n"
    "subsection Output\n set Directory = /proc/shearzone-test\n"
    " set Verbosity = 0\nend\n";
  EXPECT_THROW(run_scene(text, MPI_COMM_WORLD, true), OutputError);
}

TEST(Failure, NewtonThatDoesNotConvergeIsReportedNotWritten)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const std::string dir = scratch("newton-failure");
  const std::string text =
    default_scene() +
    "\nsubsection Nonlinear solver\n  set Maximum Newton iterations = 2\n"
    "end\nsubsection Output\n  set Directory = " +
    dir + "\n  set Verbosity = 0\nend\n";
  EXPECT_THROW(run_scene(text, MPI_COMM_WORLD, true), NumericalFailure);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));
}

// A few cases of results/continuum-stress, short enough for CI: extremes
// that must converge to the exact answer, and one that cannot reach the
// accuracy target and must say so.
TEST(Stress, TinyRegularisationConverges)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const auto s = run_scene(default_scene() + R"(
subsection Nonlinear solver
  set Final regularisation = 1e-8
end
)" + two_fixed_cycles,
                           MPI_COMM_WORLD, true, false);
  // measured: 0.02 and 0.04 deg at two cycles
  EXPECT_NEAR(s["errors"]["phi1_deg"].get<double>(), 0., 0.2);
  EXPECT_NEAR(s["errors"]["phi2_deg"].get<double>(), 0., 0.2);
  EXPECT_NEAR(s["errors"]["dissipation_relative"].get<double>(), 0., 0.01);
}

TEST(Stress, CoarsestMeshAndExtremeRatio)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // one coarse cell size of R, no initial refinement, friction ratio 20
  const auto s = run_scene(R"(
subsection Material 1
  set Static friction = 0.02
end
subsection Material 2
  set Static friction = 0.4
end
subsection Mesh refinement
  set Coarse cell size = 1
  set Initial refinements = 0
  set Adaptive cycles = 4
  set Target angle accuracy = 0
end
subsection Output
  set Verbosity = 0
end
)",
                           MPI_COMM_WORLD, true, false);
  EXPECT_EQ(s["exact"]["path"], "crossing");
  EXPECT_NEAR(s["errors"]["phi1_deg"].get<double>(), 0., 0.5);
  EXPECT_NEAR(s["errors"]["phi2_deg"].get<double>(), 0., 0.5);
  EXPECT_NEAR(s["errors"]["dissipation_relative"].get<double>(), 0., 0.02);
}

TEST(Stress, GrazingZoneReportsItsUncertainty)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // alpha = 85 deg with only two cycles: far from the 0.05 deg target, and
  // the summary must say so rather than look converged
  const auto s = run_scene(default_scene() + R"(
subsection Geometry
  set Interface angle = 85
end
subsection Mesh refinement
  set Adaptive cycles = 2
  set Maximum cycles = 2
end
subsection Output
  set Verbosity = 0
end
)",
                           MPI_COMM_WORLD, true, false);
  ASSERT_TRUE(s["angle_uncertainty_deg"].is_number());
  const double error = std::max(std::abs(s["errors"]["phi1_deg"].get<double>()),
                                std::abs(s["errors"]["phi2_deg"].get<double>()));
  EXPECT_GT(error, 0.05);
  EXPECT_GT(s["angle_uncertainty_deg"].get<double>(), 0.05);
}

TEST(RefractionEstimate, UncertaintyIsAtLeastAQuarterOfThePreviousAndTheCentreLineChange)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // converging at a ratio of 1/4 or slower, the centre line moving less
  // than 4 times as much: the change itself
  EXPECT_EQ(angle_uncertainty_from_changes(0.04, 0.08, 0.1), 0.04);
  EXPECT_EQ(angle_uncertainty_from_changes(0.04, 0.16, 0.16), 0.04);
  // a sudden drop (0.4 deg to 0.015 deg): not taken as convergence
  EXPECT_EQ(angle_uncertainty_from_changes(0.015, 0.4, 0.02), 0.1);
  // the extrapolated angles hardly moving while the centre line still
  // moves by 0.24 deg
  EXPECT_EQ(angle_uncertainty_from_changes(0.014, 0.05, 0.24), 0.06);
  // no earlier change, no centre line change: the change alone; no
  // change: no estimate
  EXPECT_EQ(angle_uncertainty_from_changes(0.03, nan, nan), 0.03);
  EXPECT_EQ(angle_uncertainty_from_changes(0.03, nan, 0.2), 0.05);
  EXPECT_TRUE(std::isnan(angle_uncertainty_from_changes(nan, 0.1, 0.1)));
}

TEST(RefractionEstimate, RichardsonExtrapolationIsExactForFirstOrder)
{
  // x(h) = 3 + 2 h: the limit from any two cell sizes
  EXPECT_NEAR(extrapolate_to_zero_cell_size(3. + 2. * 0.2, 0.2, 3. + 2. * 0.1,
                                            0.1),
              3.,
              1e-14);
  EXPECT_NEAR(extrapolate_to_zero_cell_size(3. + 2. * 0.3, 0.3, 3. + 2. * 0.1,
                                            0.1),
              3.,
              1e-14);
  // order 1/2: the result lies between the finer value and the limit
  const double fine = 3. + std::sqrt(0.1), coarse = 3. + std::sqrt(0.2);
  const double x = extrapolate_to_zero_cell_size(coarse, 0.2, fine, 0.1);
  EXPECT_GT(x, 3.);
  EXPECT_LT(x, fine);
}

TEST(Regression, HeldOutSceneNotStoppedOnACoincidentallySmallChange)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  // A scene drawn at random from the accuracy study's family
  // (results/continuum-accuracy/heldout.py, seed 1): its extrapolated angles changed by 0.015
  // deg from cycle 3 to 4 after 0.40 deg the cycle before, and stopping on
  // that change alone reported phi2 0.166 deg and the point 2.0e-3 R off.
  const auto s = run_scene(default_scene() + R"(
subsection Geometry
  set Interface angle = 31.62235
  set Interface offset = 0.226082
end
subsection Material 1
  set Static friction = 0.163862
end
subsection Material 2
  set Static friction = 0.313039
end
subsection Output
  set Verbosity = 0
end
)",
                           MPI_COMM_WORLD, true, false);
  const auto &c = s["cycles"];
  ASSERT_GE(c.size(), 5u);
  // cycle 4 would have stopped on the change alone, and was outside the bar
  EXPECT_LT(angle_change(c, 4), 0.05);
  EXPECT_GT(std::abs(c[4]["errors"]["phi2_deg"].get<double>()), 0.05);
  // the guarded estimate asks for more cycles, and the answer is within the
  // 0.05 deg accuracy target
  EXPECT_GT(c.size(), 5u);
  EXPECT_LE(std::abs(s["errors"]["phi1_deg"].get<double>()), 0.05);
  EXPECT_LE(std::abs(s["errors"]["phi2_deg"].get<double>()), 0.05);
  EXPECT_LE(s["errors"]["refraction_point_over_R"].get<double>(), 1e-3);
}

TEST(RefractionEstimate, SummaryHasTheThreeEstimatesPerCycle)
{
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "serial test";
  const auto s = run_scene(default_scene() + two_fixed_cycles,
                           MPI_COMM_WORLD, true, false);
  ASSERT_EQ(s["refraction_point_estimate"], "extrapolated centre line");
  const auto &c = s["cycles"];
  ASSERT_EQ(c.size(), 3u);
  // no second mesh yet: the first cycle reports its centre line
  EXPECT_TRUE(c[0]["extrapolated_point"].is_null());
  EXPECT_EQ(c[0]["refraction_point"], c[0]["zero_crossing"]);
  for (unsigned int k = 1; k < 3; ++k)
    {
      // the reported point is the centre line's crossing extrapolated from
      // this cycle and the one before, on the interface chord, in the size
      // of the cell the crossing was sampled from (no smaller than the
      // mesh's smallest cell)
      const double h0 = c[k - 1]["crossing_cell_size"],
                   h1 = c[k]["crossing_cell_size"];
      EXPECT_GE(h0, c[k - 1]["min_cell_size"].get<double>());
      EXPECT_GE(h1, c[k]["min_cell_size"].get<double>());
      EXPECT_LT(h1, 0.9 * h0);
      for (unsigned int d = 0; d < 2; ++d)
        {
          const double x = extrapolate_to_zero_cell_size(
            c[k - 1]["zero_crossing"][d].get<double>(), h0,
            c[k]["zero_crossing"][d].get<double>(), h1);
          EXPECT_NEAR(c[k]["extrapolated_point"][d].get<double>(), x, 1e-12);
          EXPECT_NEAR(c[k]["refraction_point"][d].get<double>(), x, 1e-12);
        }
      EXPECT_EQ(c[k]["phi1_deg"], c[k]["extrapolated_phi1_deg"]);
      EXPECT_TRUE(c[k]["largest_shear_rate_phi1_deg"].is_number());
    }
  // the uncertainty: the change of the extrapolated angles since cycle 1
  // (none before it), or a quarter of the centre line's change if larger
  EXPECT_NEAR(s["angle_uncertainty_deg"].get<double>(),
              std::max(angle_change(c, 2),
                       0.25 * angle_change(c, 2, "centre_line_")),
              1e-9);
  EXPECT_TRUE(c[1]["angle_uncertainty_deg"].is_null());
  // every estimate's error against the exact reference
  for (const char *k :
       {"phi1_deg", "largest_shear_rate_phi1_deg", "centre_line_phi2_deg",
        "extrapolated_phi2_deg", "largest_shear_rate_point_over_R",
        "zero_crossing_over_R", "extrapolated_point_over_R"})
    EXPECT_TRUE(s["errors"][k].is_number()) << k;

  // the same mesh sequence reported by the paper's definition
  const auto m = run_scene(default_scene() + two_fixed_cycles +
                             "subsection Mesh refinement\n set Refraction "
                             "point estimate = largest shear rate\nend\n",
                           MPI_COMM_WORLD, true, false);
  EXPECT_EQ(m["phi1_deg"], m["largest_shear_rate_phi1_deg"]);
  EXPECT_EQ(m["refraction_point"], m["largest_shear_rate_point"]);
  EXPECT_EQ(m["largest_shear_rate_phi2_deg"], s["largest_shear_rate_phi2_deg"]);
}
