// Bad input and failure paths of `shearzone dem`: unknown or inconsistent
// parameters, a time step above the stability limit, initial overlaps,
// corrupt or mismatched checkpoints, NaN and exploding energy; and the
// restart through a checkpoint file, compared bitwise.
#include <shearzone/common/parameters.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/scene.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

using namespace shearzone::particles;
using shearzone::InputError;
namespace fs = std::filesystem;

namespace
{
  const fs::path work = fs::temp_directory_path() /
                        ("shearzone-dem-input-" + std::to_string(getpid()));

  /// A small Lees-Edwards box scene; @p extra is appended.
  std::string scene(const std::string &name, const std::string &extra = "")
  {
    return "subsection Particles\n set Number = 300\nend\n"
           "subsection Contact\n set Friction = 0.5\nend\n"
           "subsection Box\n set Shear rate = 20\nend\n"
           "subsection Run\n set Time step = 1e-7\n set End time = 4e-5\n"
           "end\n"
           "subsection Output\n set Directory = " +
           (work / name).string() + "\n set Sample interval = 50\nend\n" +
           extra;
  }

  /// The message of the InputError thrown by run_dem, or "".
  std::string input_error(const std::string &text)
  {
    try
      {
        run_dem(text, true);
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  std::string read(const fs::path &f)
  {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)),
                       std::istreambuf_iterator<char>());
  }
} // namespace

TEST(DemInput, UnknownParameterIsNamed)
{
  const std::string m =
    input_error(scene("a", "subsection Contact\n set Frictoin = 0.3\nend\n"));
  EXPECT_NE(m.find("Frictoin"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(work / "a"));
}

TEST(DemInput, FrictionPerMaterial)
{
  const std::string m = input_error(
    scene("b", "subsection Particles\n set Materials = halves\nend\n"));
  EXPECT_NE(m.find("'Friction'"), std::string::npos) << m;
  EXPECT_NE(m.find("Fix"), std::string::npos) << m;
}

TEST(DemInput, OutOfRangeValueIsNamed)
{
  const std::string m = input_error(
    scene("c", "subsection Contact\n set Restitution coefficient = 1.5\nend\n"));
  EXPECT_NE(m.find("Restitution coefficient"), std::string::npos) << m;
}

TEST(DemInput, TimeStepAboveStabilityLimit)
{
  const std::string m =
    input_error(scene("d", "subsection Run\n set Time step = 1e-5\nend\n"));
  EXPECT_NE(m.find("largest stable step is"), std::string::npos) << m;
  EXPECT_NE(m.find("'Time step'"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(work / "d"));
}

TEST(DemInput, InitialOverlapBeyondLimit)
{
  Particles p;
  p.add({5e-3, 5e-3, 5e-3}, 1e-3, 2500., 0);
  p.add({6.8e-3, 5e-3, 5e-3}, 1e-3, 2500., 0); // overlap 0.2 r
  Box box;
  box.length = {2e-2, 2e-2, 2e-2};
  ContactParameters cp;
  EngineParameters ep;
  ep.skin = 1e-4;
  ep.time_step = 1e-7;
  Engine e(box, p, ContactModel(cp), ep);
  try
    {
      e.setup();
      FAIL() << "no error";
    }
  catch (const SetupError &err)
    {
      const std::string m = err.what();
      EXPECT_NE(m.find("Maximum initial overlap"), std::string::npos) << m;
      EXPECT_NE(m.find("0.2"), std::string::npos) << m;
    }
}

TEST(DemInput, NanAndExplodingEnergyStopTheRun)
{
  for (const double v : {std::numeric_limits<double>::quiet_NaN(), 1e4})
    {
      const DemParameters prm = read_parameters(scene("e"), true);
      Engine e = make_engine(prm);
      e.setup();
      e.run(50);
      e.particles().v[7].x = v;
      EXPECT_THROW(
        {
          try
            {
              e.run(200);
            }
          catch (const NumericalBlowUp &err)
            {
              const std::string m = err.what();
              EXPECT_NE(m.find("Fix"), std::string::npos) << m;
              throw;
            }
        },
        NumericalBlowUp);
    }
}

TEST(DemCheckpoint, RestartContinuesBitwise)
{
  // A: 400 steps with checkpoints every 200; B: 200 steps, then C restarts
  // from B's checkpoint to 400. The final checkpoints of A and C, which
  // hold the complete state and the time series, must be the same bytes.
  const std::string ck = "subsection Output\n set Checkpoint interval = 200\n"
                         " set Checkpoint file = ";
  run_dem(scene("full", ck + (work / "full.ck").string() + "\nend\n"), true);
  run_dem(scene("half", ck + (work / "half.ck").string() +
                          "\nend\nsubsection Run\n set End time = 2e-5\nend\n"),
          true);
  fs::copy_file(work / "half.ck", work / "restart.ck");
  run_dem(scene("cont", ck + (work / "cont.ck").string() +
                          "\n set Restart file = " +
                          (work / "restart.ck").string() + "\nend\n"),
          true);
  const std::string a = read(work / "full.ck"), c = read(work / "cont.ck");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == c) << "the restarted run differs";
  EXPECT_EQ(read(work / "full" / "timeseries.csv"),
            read(work / "cont" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(work / "cont" / "snapshots.xdmf"));

  // a corrupted byte, another physics parameter, a missing file
  std::string bad = read(work / "half.ck");
  bad[bad.size() / 2] ^= 0x10;
  std::ofstream(work / "bad.ck", std::ios::binary) << bad;
  std::string m = input_error(scene(
    "x", "subsection Output\n set Restart file = " + (work / "bad.ck").string() +
           "\nend\n"));
  EXPECT_NE(m.find("corrupt"), std::string::npos) << m;
  m = input_error(scene("x", "subsection Output\n set Restart file = " +
                               (work / "half.ck").string() +
                               "\nend\nsubsection Contact\n set Friction = "
                               "0.4\nend\n"));
  EXPECT_NE(m.find("other physics parameters"), std::string::npos) << m;
  m = input_error(scene("x", "subsection Output\n set Restart file = " +
                               (work / "none.ck").string() + "\nend\n"));
  EXPECT_NE(m.find("Cannot open"), std::string::npos) << m;
  std::error_code ec;
  fs::remove_all(work, ec);
}

TEST(DemWalls, ServoDrivesTheUpperWallUntilItCarriesTheLoad)
{
  // rough walls, the upper wall on the servo v_y = V_s (sigma - p)/p: it
  // first moves down at -V_s (no contact), then meets the spheres and
  // carries a force; the lower wall moves at -V/2 along x
  const DemParameters prm = read_parameters(
    std::string(SHEARZONE_SOURCE_DIR) + "/tests/prm/dem_walls_short.prm");
  Engine e = make_engine(prm);
  e.setup();
  const auto top = [&]() {
    double y = 0.;
    int n = 0;
    for (std::size_t i = 0; i < e.particles().size(); ++i)
      if (e.particles().group[i] == 2)
        {
          y += e.particles().x[i].y;
          ++n;
        }
    return y / n;
  };
  const double y0 = top();
  e.run(100);
  EXPECT_NEAR(top() - y0, -prm.pressure.servo_velocity * e.time(), 1e-12);
  EXPECT_NEAR(e.walls()[0].velocity.x,
              -0.5 * prm.box.shear_rate *
                (e.box().length.y - 2. * (2. * 1.3 + 1.) * 5e-4),
              1e-12);
  double fy = 0.;
  for (int s = 0; s < 400 && fy == 0.; ++s)
    {
      e.run(100);
      fy = e.walls()[1].force.y;
    }
  std::cout << "upper wall: moved " << y0 - top() << " m, force " << fy
            << " N at t = " << e.time() << " s\n";
  EXPECT_GT(fy, 0.); // the spheres push the wall outwards
  e.step();          // the servo reacts to the force
  EXPECT_GT(e.walls()[1].velocity.y, -prm.pressure.servo_velocity);
}
