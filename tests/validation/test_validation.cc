// The validation campaign's pieces: the campaign file (its checks before
// anything runs, the runs it declares, their DEM parameter files), the
// interface fitted to the spheres, the profiles with their block errors.
#include <gtest/gtest.h>
#include <shearzone/common/errors.h>
#include <shearzone/validation/campaign.h>
#include <shearzone/validation/report.h>
#include <shearzone/validation/validate.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace shearzone;
using namespace shearzone::validation;
namespace fs = std::filesystem;

namespace
{
  const std::string table =
    std::string(SHEARZONE_SOURCE_DIR) + "/results/calibration/mu_eff.csv";

  /// A campaign file in a fresh temporary directory; returns its path.
  std::string campaign_file(const std::string &name, const std::string &body)
  {
    const fs::path dir = fs::temp_directory_path() / ("shearzone-validation-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "campaign.prm")
      << "subsection Campaign\n  set Name = " << name
      << "\n  set Directory = " << (dir / "out").string()
      << "\n  set Systems = C: 0.1, 0.5\nend\n"
      << "subsection Calibration\n  set Table = " << table << "\nend\n"
      << body;
    return (dir / "campaign.prm").string();
  }

  Campaign read(const std::string &file, std::vector<std::string> sets = {})
  {
    ParameterFileInput in;
    in.file = file;
    in.overrides = std::move(sets);
    return read_campaign(in);
  }

  /**
   * u = tanh((y - shift) / delta) / 2 on the nodes of [-1, 1]^2 with
   * spacing 2 / (n - 1), valid everywhere or (@p disk) inside r < 0.98.
   */
  geometry::GridField tanh_field(const int n, const double shift,
                                 const double delta, const bool disk = false)
  {
    std::vector<double> x, y, v;
    std::vector<unsigned char> ok;
    const double h = 2. / (n - 1);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        {
          x.push_back(-1. + h * i);
          y.push_back(-1. + h * j);
          v.push_back(0.5 * std::tanh((y.back() - shift) / delta));
          ok.push_back(!disk || std::hypot(x.back(), y.back()) < 0.98);
        }
    return geometry::GridField::from_nodes(x, y, v, ok);
  }

  /// The InputError's message of reading @p file (empty if it reads).
  std::string error_of(const std::string &file,
                       std::vector<std::string> sets = {})
  {
    try
      {
        read(file, std::move(sets));
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace

TEST(Campaign, GroupsExpandIntoNamedRuns)
{
  const auto c = read(campaign_file(
    "groups", "subsection Runs 1\n  set Systems = C\n  set Interface angles = "
              "0, 30\n  set Inertial numbers = 0.01, 0.03\nend\n"
              "subsection Runs 2\n  set Systems = C\n  set Interface angles = 15\n"
              "  set Length = 10\n  set Averaging displacement = 160\nend\n"));
  ASSERT_EQ(c.runs.size(), 5u);
  std::vector<std::string> names;
  for (const auto &r : c.runs)
    names.push_back(r.name());
  EXPECT_EQ(names[0], "C_alpha0_R40_L20_I0.01");
  EXPECT_EQ(names[1], "C_alpha30_R40_L20_I0.01");
  EXPECT_EQ(names[3], "C_alpha30_R40_L20_I0.03");
  EXPECT_EQ(names[4], "C_alpha15_R40_L10_I0.03_T10_W160_B4");
  EXPECT_EQ(c.runs[4].compression_name(), "C_R40_L10");
  // the sweep's sphere count: 0.6 pi R^2 L / <v> at R = 40, L = 20 r_min
  EXPECT_EQ(c.runs[0].spheres(c.dem), 9310u);
  // V = 10 I sqrt(p / rho)
  EXPECT_NEAR(c.runs[3].wall_speed(c.dem), 0.06, 1e-15);
}

// The friction across the interface: a run and its compressed state of
// their own, and the DEM's rule in the parameter file.
TEST(Campaign, FrictionMixingNamesItsRunsAndCompression)
{
  const auto c = read(campaign_file(
    "mixing", "subsection Runs 1\n  set Systems = C\n  set Interface angles = "
              "30\nend\nsubsection Runs 2\n  set Systems = C\n  set Interface "
              "angles = 30\n  set Friction mixing = maximum\nend\n"));
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_EQ(c.runs[0].name(), "C_alpha30_R40_L20_I0.03");
  EXPECT_EQ(c.runs[1].name(), "C_alpha30_R40_L20_I0.03_mixmax");
  EXPECT_EQ(c.runs[1].compression_name(), "C_R40_L20_mixmax");
  EXPECT_NE(c.dem_parameter_file(c.runs[1], false)
              .find("set Friction mixing = maximum"),
            std::string::npos);
}

TEST(Campaign, DemParameterFileHoldsTheRunsPhysics)
{
  const auto c = read(campaign_file(
    "dem-file", "subsection Runs 1\n  set Systems = C\n  set Interface angles = "
                "30\n  set Interface offsets = 0.1\nend\n"));
  const std::string text = c.dem_parameter_file(c.runs[0], false);
  for (const std::string line :
       {"set Number = 9310", "set Friction = 0.1, 0.5",
        "set Interface angle = 30", "set Interface offset = 0.1",
        "set Normal stiffness = 1150", "set Walls = split cylinder",
        "set Target inertial number = 0.03", "set Blocks = 4",
        "set Friction mixing = minimum"})
    EXPECT_NE(text.find(line), std::string::npos) << line << " in\n" << text;
  EXPECT_EQ(text.find("Restart file"), std::string::npos);
  EXPECT_NE(c.dem_parameter_file(c.runs[0], true).find("set Restart file = "),
            std::string::npos);
}

// The nonlocal model's solve: the run's scales as for mu(I), the model
// named, and the campaign's amplitude for both materials; the mu(I) file
// has no amplitude.
TEST(Campaign, NonlocalModelFileNamesTheModelAndItsAmplitude)
{
  const auto c = read(campaign_file(
    "nonlocal-model", "subsection Runs 1\n  set Systems = C\n  set Interface "
                      "angles = 30\nend\nsubsection Continuum\n  set Models = "
                      "mu(I), nonlocal\n  set Nonlocal amplitude = 0.6\nend\n"));
  ASSERT_EQ(c.models.size(), 2u);
  EXPECT_EQ(c.models[1], "nonlocal");
  const std::string summary =
    R"({"R_over_Rmin": 40, "wall_speed": 0.06, "mean_diameter": 0.00115, "I_zone": 0.025})";
  const std::string nl = model_parameter_file(c, c.runs[0], summary, "nonlocal"),
                    mu = model_parameter_file(c, c.runs[0], summary, "mu(I)");
  EXPECT_NE(nl.find("set Model = nonlocal"), std::string::npos) << nl;
  std::size_t n = 0;
  for (std::size_t at = nl.find("set Nonlocal amplitude = 0.6"); at != std::string::npos;
       at = nl.find("set Nonlocal amplitude = 0.6", at + 1))
    ++n;
  EXPECT_EQ(n, 2u) << nl;
  // the same scales as the mu(I) solve
  for (const std::string line : {"set Wall speed = 0.06", "set Grain diameter = 0.00115",
                                 "set Calibrated material = mu = 0.1"})
    {
      EXPECT_NE(nl.find(line), std::string::npos) << line;
      EXPECT_NE(mu.find(line), std::string::npos) << line;
    }
  EXPECT_NE(mu.find("set Model = mu(I)"), std::string::npos) << mu;
  EXPECT_EQ(mu.find("Nonlocal amplitude"), std::string::npos) << mu;
  EXPECT_NE(error_of(campaign_file("nonlocal-bad", "subsection Runs 1\n  set "
                                                   "Systems = C\nend\n"),
                     {"Continuum/Nonlocal amplitude=0"})
              .find("Nonlocal amplitude"),
            std::string::npos);
}

// Amplitudes per material: the named one, the default for the others;
// a material of the runs without one is named before anything runs.
TEST(Campaign, NonlocalAmplitudesPerMaterial)
{
  const std::string runs = "subsection Runs 1\n  set Systems = C\n  set Interface "
                           "angles = 30\nend\nsubsection Continuum\n  set Models = "
                           "nonlocal\n  set Nonlocal amplitude = ";
  const auto c = read(campaign_file("nonlocal-per-material",
                                    runs + "mu = 0.1: 0.49, 0.45\nend\n"));
  EXPECT_EQ(c.nonlocal_amplitude(0.1), 0.49);
  EXPECT_EQ(c.nonlocal_amplitude(0.5), 0.45);
  const std::string summary = R"({"R_over_Rmin": 40, "wall_speed": 0.06, )"
                              R"("mean_diameter": 0.00115, "I_zone": 0.025})";
  const std::string nl = model_parameter_file(c, c.runs[0], summary, "nonlocal");
  const auto m1 = nl.find("subsection Material 1"), m2 = nl.find("subsection Material 2");
  ASSERT_NE(m1, std::string::npos);
  ASSERT_NE(m2, std::string::npos);
  EXPECT_NE(nl.find("set Nonlocal amplitude = 0.49", m1), std::string::npos);
  EXPECT_LT(nl.find("set Nonlocal amplitude = 0.49", m1), m2);
  EXPECT_NE(nl.find("set Nonlocal amplitude = 0.45", m2), std::string::npos);

  const std::string missing =
    error_of(campaign_file("nonlocal-missing", runs + "mu = 0.1: 0.49\nend\n"));
  EXPECT_NE(missing.find("mu = 0.5"), std::string::npos) << missing;
  EXPECT_NE(missing.find("Nonlocal amplitude"), std::string::npos) << missing;
  const std::string twice =
    error_of(campaign_file("nonlocal-twice", runs + "0.4, 0.5\nend\n"));
  EXPECT_NE(twice.find("twice"), std::string::npos) << twice;
}

// 'calibrated' (the default): the solve's file names the calibrated
// materials and leaves their amplitude to the table, which the continuum
// reads; a material of the runs whose row has no amplitude is named
// before anything runs.
TEST(Campaign, CalibratedAmplitudesAreTheTables)
{
  const std::string runs = "subsection Runs 1\n  set Systems = C\n  set Interface "
                           "angles = 30\nend\nsubsection Continuum\n  set Models = "
                           "nonlocal\nend\n";
  const auto c = read(campaign_file("nonlocal-calibrated", runs));
  EXPECT_TRUE(c.nonlocal_amplitude_from_table);
  EXPECT_FALSE(c.nonlocal_amplitude(0.5).has_value());
  const std::string summary = R"({"R_over_Rmin": 40, "wall_speed": 0.06, )"
                              R"("mean_diameter": 0.00115, "I_zone": 0.025})";
  const std::string nl = model_parameter_file(c, c.runs[0], summary, "nonlocal");
  EXPECT_EQ(nl.find("Nonlocal amplitude"), std::string::npos) << nl;
  EXPECT_NE(nl.find("set Calibrated material = mu = 0.5"), std::string::npos) << nl;
  const std::string missing = error_of(
    campaign_file("nonlocal-uncalibrated",
                  "subsection Runs 1\n  set Systems = D\nend\nsubsection "
                  "Continuum\n  set Models = nonlocal\nend\n"),
    {"Campaign/Systems=C: 0.1, 0.5; D: 0.3, 0.5"});
  EXPECT_NE(missing.find("mu = 0.3"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'calibrated'"), std::string::npos) << missing;
}

// A run group on LAMMPS: its runs named by the engine beside the native
// ones, their parameter files for `shearzone dem` with Run/Engine =
// lammps on DEM/Threads processes, without the native compressed state
// and restart (an interrupted LAMMPS run starts again).
TEST(Campaign, LammpsGroupNamesItsRunsAndEngine)
{
  const auto c = read(campaign_file(
    "engine", "subsection Runs 1\n  set Systems = C\n  set Interface angles = "
              "30\nend\nsubsection Runs 2\n  set Systems = C\n  set Interface "
              "angles = 30\n  set Engine = lammps\nend\n"
              "subsection DEM\n  set Threads = 2\nend\n"));
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_EQ(c.runs[0].name(), "C_alpha30_R40_L20_I0.03");
  EXPECT_EQ(c.runs[1].name(), "C_alpha30_R40_L20_I0.03_lammps");
  const std::string native = c.dem_parameter_file(c.runs[0], true);
  const std::string lammps = c.dem_parameter_file(c.runs[1], true);
  EXPECT_EQ(native.find("set Engine"), std::string::npos);
  EXPECT_NE(native.find("set Compressed state = "), std::string::npos);
  EXPECT_NE(native.find("set Restart file = "), std::string::npos);
  EXPECT_NE(lammps.find("set Engine = lammps"), std::string::npos) << lammps;
  EXPECT_NE(lammps.find("set Processes = 2"), std::string::npos) << lammps;
  EXPECT_EQ(lammps.find("Compressed state"), std::string::npos) << lammps;
  EXPECT_EQ(lammps.find("Restart file"), std::string::npos) << lammps;
  // the same physics otherwise
  for (const std::string line :
       {"set Number = 9310", "set Friction = 0.1, 0.5",
        "set Interface angle = 30", "set Normal stiffness = 1150"})
    EXPECT_NE(lammps.find(line), std::string::npos) << line;
}

TEST(Campaign, BadEntriesAreNamedBeforeAnythingRuns)
{
  const std::string runs = "subsection Runs 1\n  set Systems = C\nend\n";
  // an angle out of range
  EXPECT_NE(error_of(campaign_file("angle", "subsection Runs 1\n  set Systems = C\n"
                                            "  set Interface angles = 95\nend\n"))
              .find("'Interface angles'"),
            std::string::npos);
  // a system no one declared
  EXPECT_NE(error_of(campaign_file("system", "subsection Runs 1\n  set Systems = "
                                             "B\nend\n"))
              .find("the system 'B' is not declared"),
            std::string::npos);
  // a material the table lacks, with no calibration campaign
  const std::string f = campaign_file("material", runs);
  const std::string missing =
    error_of(f, {"Campaign/Systems=D: 0.33, 0.5", "Runs 1/Systems=D"});
  EXPECT_NE(missing.find("mu = 0.33"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'Calibration/Campaign'"), std::string::npos);
  // a table that does not exist
  EXPECT_NE(error_of(f, {"Calibration/Table=/nonexistent/mu_eff.csv"})
              .find("'Table'"),
            std::string::npos);
  // a malformed system
  EXPECT_NE(error_of(f, {"Campaign/Systems=C 0.1 0.5"}).find("'Systems'"),
            std::string::npos);
  // nothing wrong
  EXPECT_EQ(error_of(f), "");
}

TEST(Campaign, DirectoryOfAnotherCampaignIsRefused)
{
  const std::string f = campaign_file("directory", "subsection Runs 1\n  set "
                                                   "Systems = C\nend\n");
  const Campaign c = read(f);
  fs::create_directories(c.directory);
  std::ofstream(c.directory + "/campaign.name") << "another\n";
  const std::string e = error_of(f);
  EXPECT_NE(e.find("'Directory'"), std::string::npos) << e;
  EXPECT_NE(e.find("'another'"), std::string::npos) << e;
  // its own name is fine
  std::ofstream(c.directory + "/campaign.name") << "directory\n";
  EXPECT_EQ(error_of(f), "");
  // a directory with other files than runs/ and no name is refused
  fs::remove(c.directory + "/campaign.name");
  std::ofstream(c.directory + "/notes.txt") << "x\n";
  EXPECT_NE(error_of(f).find("'notes.txt'"), std::string::npos);
}

// Spheres of two materials split by a known line (alpha = 33 deg, offset
// 0.05 R) with a few strays: the fit finds the line, not the nominal one.
TEST(InterfaceFit, RecoversATiltedShiftedBoundary)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1., 1.);
  const double a = 33. * M_PI / 180., c = 0.05;
  std::vector<SphereMaterial> s;
  while (s.size() < 20000)
    {
      const double x = u(rng), y = u(rng);
      if (x * x + y * y > 1.)
        continue;
      const double sd = x * std::cos(a) - y * std::sin(a) - c;
      s.push_back({x, y, sd < 0. ? 1u : 2u});
    }
  // strays: 1 % on the wrong side, far from the line
  for (std::size_t i = 0; i < 200; ++i)
    s[i].material = 3 - s[i].material;
  const auto fit = fit_interface(s, 30., 0.);
  EXPECT_NEAR(fit.alpha_deg, 33., 0.1);
  EXPECT_NEAR(fit.offset_over_R, 0.05, 0.003);
  EXPECT_LE(fit.misclassified, 200u + 20u);
  EXPECT_GT(fit.misclassified_nominal, fit.misclassified + 100u);
  EXPECT_EQ(fit.spheres, s.size());
  EXPECT_THROW(fit_interface({{0., 0., 1}}, 30., 0.), std::invalid_argument);
}

// Blocks u_b = u + b e: the profile's error is the standard error of the
// blocks' values, and the width's that of their widths.
TEST(StationProfiles, ErrorsFromTheBlocks)
{
  const auto field = [](const double shift, const double delta) {
    return tanh_field(101, shift, delta);
  };
  const auto mean = field(0., 0.1);
  std::vector<geometry::GridField> blocks{field(0., 0.09), field(0., 0.11),
                                          field(0., 0.1), field(0., 0.1)};
  geometry::Station st;
  st.point = {{0.1, 0.}};
  st.normal = {{0., 1.}};
  const auto p = station_profiles(mean, blocks, {st}, 0.6, 0.01);
  ASSERT_EQ(p.size(), 1u);
  ASSERT_TRUE(p[0].width && p[0].width_error);
  const double k = 2. * std::atanh(0.5);
  EXPECT_NEAR(*p[0].width, k * 0.1, 2e-3);
  // widths k (0.09, 0.11, 0.1, 0.1): standard error k 0.01 sqrt(2/3) / 2
  EXPECT_NEAR(*p[0].width_error, k * 0.01 * std::sqrt(2. / 3.) / 2., 3e-4);
  // at the centre every block has u = 0: no spread
  const std::size_t mid = p[0].mean.n.size() / 2;
  ASSERT_TRUE(p[0].error[mid].has_value());
  EXPECT_NEAR(*p[0].error[mid], 0., 1e-12);
  // without blocks: no errors
  const auto q = station_profiles(mean, {}, {st}, 0.6, 0.01);
  EXPECT_FALSE(q[0].width_error.has_value());
  EXPECT_TRUE(q[0].error.empty());
}

// The wall and the preparation: names, the compressed state they share
// (the own-materials preparation compresses each interface anew), the
// DEM entries only where they are not the defaults, and the reference
// group of each run.
TEST(Campaign, WallAndPreparationNameTheirRunsAndCompression)
{
  const auto c = read(campaign_file(
    "variants", "subsection Runs 1\n  set Systems = C\n  set Interface angles = "
                "30\nend\nsubsection Runs 2\n  set Systems = C\n  set Interface "
                "angles = 30\n  set Wall roughness = lattice\nend\n"
                "subsection Runs 3\n  set Systems = C\n  set Interface angles = "
                "30, 45\n  set Preparation = own materials\nend\n"));
  ASSERT_EQ(c.runs.size(), 4u);
  EXPECT_EQ(c.runs[1].name(), "C_alpha30_R40_L20_I0.03_wallL");
  EXPECT_EQ(c.runs[1].compression_name(), "C_R40_L20_wallL");
  EXPECT_EQ(c.runs[2].name(), "C_alpha30_R40_L20_I0.03_prepOwn");
  EXPECT_EQ(c.runs[2].compression_name(), "C_alpha30_R40_L20_prepOwn");
  EXPECT_EQ(c.runs[3].compression_name(), "C_alpha45_R40_L20_prepOwn");
  EXPECT_EQ(c.runs[0].group, 1u);
  EXPECT_EQ(c.runs[1].group, 2u);
  EXPECT_EQ(c.runs[3].group, 3u);
  const std::string plain = c.dem_parameter_file(c.runs[0], false);
  EXPECT_EQ(plain.find("Wall roughness"), std::string::npos);
  EXPECT_EQ(plain.find("Preparation"), std::string::npos);
  EXPECT_NE(c.dem_parameter_file(c.runs[1], false).find("set Wall roughness = lattice"),
            std::string::npos);
  EXPECT_NE(c.dem_parameter_file(c.runs[2], false).find("set Preparation = own materials"),
            std::string::npos);
}

// The centre line against another interface: a straight zone along y = 0
// (u = tanh(y / w) / 2) crosses the line x cos a - y sin a = c at (c /
// cos a, 0), where the lines to A and B make the angle a with its normal
// if c = 0, and the angles of angles_from_point() in general.
TEST(CentreCrossing, OfAStraightZoneOnATiltedShiftedInterface)
{
  const auto u = tanh_field(201, 0., 0.05, true);
  for (const auto &[a, c] : std::vector<std::pair<double, double>>{
         {30., 0.}, {28.6, -0.018}, {58.3, 0.012}})
    {
      const geometry::SplitCylinder g(1., a * M_PI / 180., c);
      const auto x0 = centre_crossing(u, g, 0.005);
      ASSERT_TRUE(x0.has_value()) << a;
      EXPECT_NEAR(x0->point[0], c / std::cos(a * M_PI / 180.), 1e-3) << a;
      EXPECT_NEAR(x0->point[1], 0., 1e-3) << a;
      const auto ang = g.angles_from_point({{c / std::cos(a * M_PI / 180.), 0.}});
      EXPECT_NEAR(x0->phi1_deg, ang[0] * 180. / M_PI, 0.05) << a;
      EXPECT_NEAR(x0->phi2_deg, ang[1] * 180. / M_PI, 0.05) << a;
      if (c == 0.)
        EXPECT_NEAR(x0->phi1_deg, a, 0.05);
    }
  // a field without a sign change (its zone moved out of the disk) has no
  // crossing
  EXPECT_FALSE(centre_crossing(tanh_field(201, 5., 0.05, true),
                               geometry::SplitCylinder(1., 0.5, 0.), 0.005)
                 .has_value());
}
