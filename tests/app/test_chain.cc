// The chain from the calibration to the continuum, across modules:
// synthetic plane-shear points of known laws go through the campaign's
// report into mu_eff.csv; the table reader, the continuum's calibrated
// materials and the solver's dissipation potential get those laws back.
#include <deal.II/base/parameter_handler.h>

#include <shearzone/calibration/campaign.h>
#include <shearzone/continuum/parameters.h>
#include <shearzone/continuum/run.h>
#include <shearzone/rheology/calibration_table.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

using namespace shearzone;
namespace fs = std::filesystem;

namespace
{
  /// The generating laws of the synthetic points, by microscopic friction.
  const std::map<double, std::function<double(double)>> &laws()
  {
    static const std::map<double, std::function<double(double)>> l = {
      // a power law (frictionless spheres): mu(I) fits it badly
      {0., [](double I) { return 0.1 + 0.4 * std::pow(I, 0.45); }},
      // a mu(I) law
      {0.5, [](double I) { return 0.36 + 0.44 * I / (0.4 + I); }},
      // linear in I: the mu(I) law's I_0 runs to its bound
      {1., [](double I) { return 0.35 + 0.6 * I; }}};
    return l;
  }

  /// Write the campaign's points as finished, with the generating laws'
  /// values and error bars of 1e-3, and the report; returns the campaign.
  calibration::CampaignParameters synthetic_campaign(const std::string &dir)
  {
    fs::remove_all(dir);
    const calibration::CampaignParameters prm = calibration::read_campaign(
      "subsection Campaign\n  set Directory = " + dir +
        "\n  set Frictions = 0, 0.5, 1\n"
        "  set Inertial numbers = 1e-3, 3e-3, 1e-2, 3e-2, 1e-1\nend\n",
      true);
    for (const calibration::PlaneShearParameters &p : prm.points())
      {
        calibration::PlaneShearResult r;
        r.inertial_number = p.inertial_number;
        r.mu_eff = laws().at(p.friction)(p.inertial_number);
        r.mu_eff_error = r.mu_eff_error_blocking = 1e-3;
        r.error_converged = r.reached_target = true;
        const std::string point_dir = dir + "/points/" + p.name();
        fs::create_directories(point_dir);
        calibration::write_result(p, point_dir, r);
      }
    calibration::write_report(prm);
    return prm;
  }

  continuum::RunParameters read_run(const std::string &text)
  {
    dealii::ParameterHandler prm;
    continuum::RunParameters p;
    continuum::read_parameters(text, prm, p, true);
    return p;
  }

  std::string calibrated_scene(const std::string &table,
                               const std::string &model,
                               const std::string &m1,
                               const std::string &extra = "")
  {
    return "subsection Calibration\n  set Table = " + table + "\nend\n"
           "subsection Material 1\n  set Calibrated material = " + m1 + "\n" +
           extra + "end\n"
           "subsection Material 2\n  set Calibrated material = mu = 0.5\nend\n"
           "subsection Rheology\n  set Model = " + model + "\nend\n";
  }
} // namespace

// The report chooses each material's form, writes it, and every reader gets
// the generating law back.
TEST(Chain, SyntheticPointsThroughTheReportIntoTheContinuum)
{
  const std::string dir = "chain-synthetic";
  synthetic_campaign(dir);
  const std::string file = dir + "/mu_eff.csv";
  const rheology::CalibrationTable table = rheology::CalibrationTable::read(file);
  ASSERT_EQ(table.materials.size(), 3u);
  ASSERT_TRUE(table.has_covariances);
  const auto &m0 = table.find(0., "test"), &m5 = table.find(0.5, "test"),
             &m1 = table.find(1., "test");
  EXPECT_EQ(m0.form, rheology::LawForm::power_law);
  EXPECT_EQ(m5.form, rheology::LawForm::mu_i);
  EXPECT_EQ(m1.form, rheology::LawForm::power_law) << "I_0 at its bound";
  // the report's pictures: PNG files
  for (const char *png : {"mu_eff_vs_mu.png", "mu_of_I.png", "residuals.png"})
    {
      std::ifstream in(dir + "/" + png, std::ios::binary);
      char head[8] = {};
      in.read(head, 8);
      EXPECT_EQ(std::string(head, 8), std::string("\x89PNG\r\n\x1a\n", 8))
        << png;
    }
  EXPECT_TRUE(std::isinf(m1.I_0_error));
  // the exact points are fitted to well below their error bars
  for (const double mu : {0., 0.5, 1.})
    for (const double I : {1e-3, 5e-3, 2e-2, 1e-1})
      {
        const auto &m = table.find(mu, "test");
        EXPECT_NEAR(m.evaluate(I), laws().at(mu)(I), 2e-5)
          << "mu = " << mu << ", I = " << I;
        const double e = m.standard_error(I);
        EXPECT_TRUE(e > 0. && e < 2e-3) << "mu = " << mu << ": " << e;
      }
  EXPECT_NEAR(m0.power.mu_0, 0.1, 1e-4);
  EXPECT_NEAR(m0.power.b, 0.45, 1e-3);
  EXPECT_NEAR(m5.mu_i.I_0, 0.4, 1e-3);
  EXPECT_NEAR(m0.mu_eff(), 0.1, 1e-4);

  // the continuum: quasi-static takes mu_eff, mu(I) the adopted form
  const continuum::RunParameters q =
    read_run(calibrated_scene(file, "quasi-static", "mu = 0"));
  EXPECT_EQ(q.material[0].law.form, rheology::LawForm::mu_i);
  EXPECT_EQ(q.material[0].law.static_friction(), m0.mu_eff());
  EXPECT_EQ(q.material[1].law.static_friction(), m5.mu_eff());
  const continuum::RunParameters r =
    read_run(calibrated_scene(file, "mu(I)", "mu = 0"));
  ASSERT_EQ(r.material[0].law.form, rheology::LawForm::power_law);
  EXPECT_EQ(r.material[0].law.power.mu_0, m0.power.mu_0);
  EXPECT_EQ(r.material[0].law.power.a, m0.power.a);
  EXPECT_EQ(r.material[0].law.power.b, m0.power.b);
  ASSERT_EQ(r.material[1].law.form, rheology::LawForm::mu_i);
  EXPECT_EQ(r.material[1].law.mu_i.mu_2, m5.mu_i.mu_2);
  // the solver's potential: Phi'(gamma) is the law at I = k gamma
  const rheology::DissipationPotential phi = r.potential(0);
  const double k = r.material[0].grain_diameter *
                   std::sqrt(r.material[0].grain_density / r.loading.pressure);
  for (const double gamma : {1e-2, 1., 30.})
    EXPECT_NEAR(phi.first_derivative(gamma), laws().at(0.)(k * gamma), 2e-5);
}

// The committed calibration: a mu(I) run of the frictionless material uses
// the power law the calibration adopted (its mu(I) fit has chi^2 = 44), and
// the solve converges with it.
TEST(Chain, CommittedTablePowerLawMaterialIsSolvedWithThePowerLaw)
{
  const std::string table =
    SHEARZONE_SOURCE_DIR "/results/calibration/mu_eff.csv";
  const rheology::CalibrationTable calibration =
    rheology::CalibrationTable::read(table);
  ASSERT_TRUE(calibration.has_covariances);
  const rheology::CalibratedMaterial &m = calibration.find(0., "test");
  ASSERT_EQ(m.form, rheology::LawForm::power_law);
  const std::string text =
    calibrated_scene(table, "mu(I)", "mu = 0",
                     "  set Grain diameter = 1.15e-3\n") +
    "subsection Geometry\n  set Radius = 0.02\nend\n"
    "subsection Loading\n  set Pressure = 100\n  set Wall speed = 0.06\nend\n"
    "subsection Mesh refinement\n  set Adaptive cycles = 1\n"
    "  set Target angle accuracy = 0\nend\n"
    "subsection Output\n  set Verbosity = 0\nend\n";
  const continuum::RunParameters p = read_run(text);
  ASSERT_EQ(p.material[0].law.form, rheology::LawForm::power_law);
  EXPECT_EQ(p.material[0].law.power.mu_0, m.power.mu_0);
  const rheology::DissipationPotential phi = p.potential(0);
  const double k = 1.15e-3 * std::sqrt(2500. / 100.);
  for (const double gamma : {0.1, 3.})
    EXPECT_DOUBLE_EQ(phi.first_derivative(gamma),
                     m.power.mu_0 + m.power.a * std::pow(k * gamma, m.power.b));
  const nlohmann::json s = continuum::run_scene(text, MPI_COMM_WORLD, true,
                                                false);
  EXPECT_TRUE(std::isfinite(s["dissipation"].get<double>()));
  EXPECT_TRUE(s["zone_crosses_interface"].get<bool>());
}

// Calibrated materials that cannot be used are refused with the reason.
TEST(Chain, ContinuumRefusesUnusableCalibratedMaterials)
{
  const std::string dir = "chain-refused";
  synthetic_campaign(dir);
  const std::string file = dir + "/mu_eff.csv";
  const auto refused = [&](const std::string &t, const std::string &word) {
    try
      {
        read_run(t);
      }
    catch (const InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find(word), std::string::npos)
          << e.what();
        return;
      }
    ADD_FAILURE() << "accepted:\n" << t;
  };
  refused(calibrated_scene(file, "quasi-static", "mu = 0.3"),
          "no material of microscopic friction mu = 0.3");
  refused(calibrated_scene(file, "quasi-static", "sand"), "'mu = 0.5'");
  refused(calibrated_scene(file, "quasi-static", "mu = 0",
                           "  set Static friction = 0.2\n"),
          "also sets 'Static friction'");
  refused(calibrated_scene(dir + "/no-such-table.csv", "quasi-static",
                           "mu = 0"),
          "cannot be read");
  // a table with a hand-edited entry names its line and column
  std::string text;
  {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  const auto second_line = text.find('\n') + 1;
  const auto field = text.find(',', second_line) + 1;
  text.replace(field, text.find(',', field) - field, "0.1x");
  {
    std::ofstream out(dir + "/edited.csv");
    out << text;
  }
  refused(calibrated_scene(dir + "/edited.csv", "quasi-static", "mu = 0"),
          "line 2, column 2 ('mu_eff'): '0.1x' is not a number");
}
