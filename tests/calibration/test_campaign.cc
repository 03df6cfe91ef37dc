// The plane-shear point and the campaign of `shearzone calibrate`: a tiny run reaches a steady state with a finite error bar; an
// interrupted campaign finishes without recomputing finished points and
// continues a half-finished one bitwise; bad input is refused.
#include <gtest/gtest.h>

#include <shearzone/calibration/campaign.h>

#include <deal.II/base/parameter_handler.h>

#include <deal.II/base/mpi.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <sstream>

using namespace shearzone::calibration;
namespace fs = std::filesystem;

namespace
{
  /// A tiny, fast point: 300 spheres, I = 0.1.
  PlaneShearParameters tiny(const double mu)
  {
    PlaneShearParameters p;
    p.friction = mu;
    p.inertial_number = 0.1;
    p.particles = 300;
    p.transient_strain = 0.5;
    p.minimum_strain = 1.;
    p.maximum_strain = 2.;
    p.target_error = 0.02;
    return p;
  }

  std::string slurp(const std::string &file)
  {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  PointControl quiet()
  {
    PointControl c;
    c.log = [](const std::string &) {};
    return c;
  }
} // namespace

TEST(PlaneShear, TinyRunIsSteadyWithErrorBar)
{
  const std::string dir = "calibration-tiny";
  fs::remove_all(dir);
  PlaneShearResult r;
  ASSERT_EQ(run_point(tiny(0.5), dir, quiet(), r), PointStatus::finished);
  EXPECT_TRUE(std::isfinite(r.mu_eff));
  // frictional spheres at I = 0.1: mu_eff about 0.45 (GDR MiDi 2004,
  // da Cruz et al. 2005); a wide window, the tiny box fluctuates
  EXPECT_GT(r.mu_eff, 0.3);
  EXPECT_LT(r.mu_eff, 0.6);
  EXPECT_GT(r.mu_eff_error, 0.);
  EXPECT_LE(r.mu_eff_error, 0.02);
  EXPECT_TRUE(r.error_converged);
  EXPECT_LT(r.drift_z, 3.);
  EXPECT_GT(r.volume_fraction, 0.5);
  EXPECT_LT(r.volume_fraction, 0.62);
  // the servo holds sigma_yy at p, so the inertial number reached is the
  // imposed one
  EXPECT_NEAR(r.normal_stress, 1., 0.02);
  EXPECT_NEAR(r.inertial_number, 0.1, 0.002);
  // the averaging starts at the last sample before the transient strain
  EXPECT_GT(r.transient_strain, 0.5 - 0.006);
  EXPECT_GE(r.averaged_strain, 1.);
  EXPECT_TRUE(fs::exists(dir + "/result.json"));
  EXPECT_TRUE(fs::exists(dir + "/samples.csv"));
  PlaneShearResult again;
  EXPECT_TRUE(read_result(tiny(0.5), dir, again));
  EXPECT_EQ(again.mu_eff, r.mu_eff);
  // a stricter stopping rule does not accept the old result
  PlaneShearParameters stricter = tiny(0.5);
  stricter.target_error = 0.001;
  EXPECT_FALSE(read_result(stricter, dir, again));
}

TEST(Campaign, ResumeNeitherRecomputesNorRestarts)
{
  const std::string dir = "calibration-resume";
  fs::remove_all(dir);
  fs::remove_all("calibration-reference");
  const std::string text =
    "subsection Campaign\n"
    "  set Directory = " + dir + "\n"
    "  set Frictions = 0, 0.5\n"
    "  set Inertial numbers = 0.1\n"
    "  set Progress interval = 1000\n"
    "end\n"
    "subsection Plane shear\n"
    "  set Particles = 300\n"
    "  set Transient strain = 0.5\n"
    "  set Minimum averaging strain = 1\n"
    "  set Maximum averaging strain = 2\n"
    "  set Target error = 0.02\n"
    "end\n";
  const CampaignParameters c = read_campaign(text, true);
  ASSERT_EQ(c.points().size(), 2u);
  const PlaneShearParameters a = c.points()[0], b = c.points()[1];
  // the reference: b uninterrupted
  PlaneShearResult ref;
  ASSERT_EQ(run_point(b, "calibration-reference", quiet(), ref),
            PointStatus::finished);
  // the state of an interrupted campaign: a finished, b stopped half-way
  PlaneShearResult r;
  ASSERT_EQ(run_point(a, dir + "/points/" + a.name(), quiet(), r),
            PointStatus::finished);
  PointControl half = quiet();
  half.stop_at_strain = 0.8;
  ASSERT_EQ(run_point(b, dir + "/points/" + b.name(), half, r),
            PointStatus::interrupted);
  ASSERT_FALSE(fs::exists(dir + "/points/" + b.name() + "/result.json"));
  const std::string a_result = dir + "/points/" + a.name() + "/result.json";
  const std::string a_text = slurp(a_result);
  const auto a_time = fs::last_write_time(a_result);
  // the campaign finishes it
  ASSERT_EQ(run_campaign(c), 0);
  EXPECT_EQ(slurp(a_result), a_text);
  EXPECT_EQ(fs::last_write_time(a_result), a_time);
  PlaneShearResult resumed;
  ASSERT_TRUE(read_result(b, dir + "/points/" + b.name(), resumed));
  // continued from its checkpoint: bitwise the uninterrupted answer
  EXPECT_EQ(resumed.mu_eff, ref.mu_eff);
  EXPECT_EQ(resumed.mu_eff_error, ref.mu_eff_error);
  EXPECT_EQ(resumed.steps, ref.steps);
  // the report
  EXPECT_NE(slurp(dir + "/points.csv").find("mu,I,mu_eff,mu_eff_err,phi,Z,N,kappa"),
            std::string::npos);
  std::ifstream in(dir + "/points.csv");
  std::string line;
  int rows = 0;
  while (std::getline(in, line))
    ++rows;
  EXPECT_EQ(rows, 3);
  // a run with nothing left to do recomputes nothing
  ASSERT_EQ(run_campaign(c), 0);
  EXPECT_EQ(fs::last_write_time(a_result), a_time);
  // nor does a point run on its own (another campaign finished it)
  PlaneShearResult again;
  ASSERT_EQ(run_point(a, dir + "/points/" + a.name(), quiet(), again),
            PointStatus::finished);
  EXPECT_EQ(fs::last_write_time(a_result), a_time);
  EXPECT_EQ(slurp(a_result), a_text);
}

TEST(Campaign, BadInput)
{
  using shearzone::InputError;
  const std::string head = "subsection Campaign\n  set Directory = calibration-bad\n";
  const auto fails = [&](const std::string &body, const std::string &word) {
    try
      {
        read_campaign(head + body, true);
      }
    catch (const InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find(word), std::string::npos)
          << e.what();
        return;
      }
    ADD_FAILURE() << "accepted: " << body;
  };
  fails("  set Frictions = 0, x\nend\n", "Frictions");
  fails("  set Inertial numbers = 0, 0.1\nend\n", "Inertial numbers");
  fails("  set Additional points = mu=0.5\nend\n", "needs both");
  fails("  set Additional points = mu=0.5 I=1e-3 foo=1\nend\n", "unknown key");
  fails("end\nsubsection Plane shear\n  set Time step = 0.5\nend\n",
        "Time step");
  fails("end\nsubsection Plane shear\n  set Sample strain = 0.5\nend\n",
        "Sample strain");
  fails("  set Frictions = 0.5\n  set Misspelt = 1\nend\n", "Misspelt");
}

// A checkpoint of other physics is refused with the reason.
TEST(Campaign, MismatchedCheckpointRefused)
{
  const std::string dir = "calibration-mismatch";
  fs::remove_all(dir);
  PointControl stop = quiet();
  stop.stop_at_strain = 0.;
  PlaneShearResult r;
  ASSERT_EQ(run_point(tiny(0.5), dir, stop, r), PointStatus::interrupted);
  PlaneShearParameters other = tiny(0.5);
  other.restitution = 0.9;
  try
    {
      run_point(other, dir, quiet(), r);
      ADD_FAILURE() << "a mismatched checkpoint was accepted";
    }
  catch (const shearzone::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("hash"), std::string::npos)
        << e.what();
    }
}

// The shear of a point in LAMMPS (Engine = lammps, pair granular), from
// the native compression: the tiny point's mu_eff as the native point's
// within 3 combined standard errors (the two are independent trajectories
// after the first steps), sigma_yy = p, the imposed I; an interrupted point continues after its last finished segment
// and gives the uninterrupted answer bitwise; a missing executable is a
// clear failure without a result. Skipped where `lmp` was not found.
TEST(PlaneShearLammps, TinyPointAgreesWithNativeAndContinues)
{
  const std::string lmp = SHEARZONE_LAMMPS;
  if (lmp.find("NOTFOUND") != std::string::npos)
    GTEST_SKIP() << "LAMMPS (`lmp`) was not found at configure time: "
                    "install it (Debian: lammps) and configure again";
  PlaneShearParameters native = tiny(0.5), lammps = tiny(0.5);
  lammps.engine = "lammps";
  lammps.lammps_command = lmp;
  EXPECT_EQ(lammps.name(), native.name() + "_lammps");
  EXPECT_NE(lammps.physics_hash(), native.physics_hash());
  fs::remove_all("calibration-lammps-native");
  fs::remove_all("calibration-lammps");
  fs::remove_all("calibration-lammps-resumed");
  PlaneShearResult n, l;
  ASSERT_EQ(run_point(native, "calibration-lammps-native", quiet(), n),
            PointStatus::finished);
  ASSERT_EQ(run_point(lammps, "calibration-lammps", quiet(), l),
            PointStatus::finished);
  std::cout << "native mu_eff " << n.mu_eff << " +- " << n.mu_eff_error
            << ", LAMMPS " << l.mu_eff << " +- " << l.mu_eff_error
            << "; volume fraction " << n.volume_fraction << ", "
            << l.volume_fraction << "\n";
  const auto z = [](double a, double ea, double b, double eb) {
    return std::fabs(a - b) / std::sqrt(ea * ea + eb * eb);
  };
  EXPECT_LT(z(n.mu_eff, n.mu_eff_error, l.mu_eff, l.mu_eff_error), 3.);
  // the tiny box's volume fraction wanders over strains longer than its
  // window: compared within 1 % (the statistical comparison is the
  // calibration's point of 2000 spheres, results/dem-lammps-plane-shear)
  EXPECT_NEAR(l.volume_fraction, n.volume_fraction, 0.01 * n.volume_fraction);
  EXPECT_NEAR(l.normal_stress, 1., 0.03);
  EXPECT_NEAR(l.inertial_number, 0.1, 0.003);
  EXPECT_GE(l.averaged_strain, 1.);
  EXPECT_GT(l.steps, 0u);
  EXPECT_NE(slurp("calibration-lammps/result.json").find("\"engine\": \"lammps\""),
            std::string::npos);
  EXPECT_TRUE(fs::exists("calibration-lammps/samples.csv"));
  // stopped after its first segment (the transient, to strain 0.5), then
  // continued
  PointControl half = quiet();
  half.stop_at_strain = 0.4;
  PlaneShearResult r;
  ASSERT_EQ(run_point(lammps, "calibration-lammps-resumed", half, r),
            PointStatus::interrupted);
  ASSERT_FALSE(fs::exists("calibration-lammps-resumed/result.json"));
  ASSERT_TRUE(fs::exists("calibration-lammps-resumed/lammps/restart_0.lammps"));
  ASSERT_FALSE(fs::exists("calibration-lammps-resumed/lammps/log_1.lammps"));
  ASSERT_EQ(run_point(lammps, "calibration-lammps-resumed", quiet(), r),
            PointStatus::finished);
  EXPECT_EQ(r.mu_eff, l.mu_eff);
  EXPECT_EQ(r.mu_eff_error, l.mu_eff_error);
  EXPECT_EQ(r.samples, l.samples);
  // a missing executable
  PlaneShearParameters bad = lammps;
  bad.lammps_command = "/nonexistent/lmp";
  fs::remove_all("calibration-lammps-bad");
  try
    {
      run_point(bad, "calibration-lammps-bad", quiet(), r);
      ADD_FAILURE() << "a missing LAMMPS executable was not reported";
    }
  catch (const std::exception &e)
    {
      EXPECT_NE(std::string(e.what()).find("LAMMPS command"), std::string::npos)
        << e.what();
    }
  EXPECT_FALSE(fs::exists("calibration-lammps-bad/result.json"));
}
