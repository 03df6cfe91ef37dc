// Bad input and failure paths of `shearzone dem`: unknown or inconsistent
// parameters, a time step above the stability limit, initial overlaps,
// corrupt or mismatched checkpoints, NaN and exploding energy; and the
// restart through a checkpoint file, compared bitwise; the outputs of an
// interrupted run (time series as it goes, snapshots kept on restart) and
// the HDF5 snapshot layout.
#include <shearzone/common/parameters.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/scene.h>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <thread>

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

namespace
{
  /// The snapshot files of @p dir, sorted.
  std::vector<std::string> snapshot_files(const fs::path &dir)
  {
    std::vector<std::string> v;
    for (const auto &e : fs::directory_iterator(dir))
      if (e.path().extension() == ".h5")
        v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }

  /// The scene of the interruption tests: 1000 steps, checkpoints every
  /// 200, snapshots every 100, into @p name.
  std::string long_scene(const std::string &name, const std::string &output,
                         const double end_time = 1e-4)
  {
    return scene(name, "subsection Output\n set Checkpoint interval = 200\n"
                       " set Snapshot interval = 100\n" +
                         output + "end\nsubsection Run\n set End time = " +
                         std::to_string(end_time) + "\nend\n");
  }
} // namespace

TEST(DemSnapshot, HdfDatasetsTypesShapesAndUnits)
{
  const fs::path dir = work / "h5";
  run_dem(scene("h5", "subsection Box\n set Walls = rough y\nend\n"
                      "subsection Run\n set End time = 1e-6\nend\n"),
          true);
  const fs::path file = dir / "snapshot_000000000.h5";
  ASSERT_TRUE(fs::exists(file));
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  struct Expected
  {
    const char *name;
    int rank;
    H5T_class_t type;
    const char *units;
  };
  hsize_t n = 0;
  for (const Expected &x :
       {Expected{"position", 2, H5T_FLOAT, "m"},
        Expected{"velocity", 2, H5T_FLOAT, "m/s"},
        Expected{"angular_velocity", 2, H5T_FLOAT, "1/s"},
        Expected{"force", 2, H5T_FLOAT, "N"},
        Expected{"radius", 1, H5T_FLOAT, "m"},
        Expected{"id", 1, H5T_INTEGER, "1"},
        Expected{"material", 1, H5T_INTEGER, "1"},
        Expected{"group", 1, H5T_INTEGER, "1"}})
    {
      SCOPED_TRACE(x.name);
      const hid_t set = H5Dopen2(f, x.name, H5P_DEFAULT);
      ASSERT_GE(set, 0);
      const hid_t space = H5Dget_space(set);
      hsize_t dims[2] = {0, 0};
      EXPECT_EQ(H5Sget_simple_extent_ndims(space), x.rank);
      H5Sget_simple_extent_dims(space, dims, nullptr);
      if (n == 0)
        n = dims[0];
      EXPECT_EQ(dims[0], n);
      EXPECT_GT(n, 300u); // the free spheres and the walls'
      if (x.rank == 2)
        EXPECT_EQ(dims[1], 3u);
      const hid_t type = H5Dget_type(set);
      EXPECT_EQ(H5Tget_class(type), x.type);
      EXPECT_EQ(H5Tget_size(type), 8u);
      if (x.type == H5T_INTEGER)
        EXPECT_EQ(H5Tget_sign(type), H5T_SGN_2);
      H5Tclose(type);
      // the units, a string attribute
      const hid_t a = H5Aopen(set, "units", H5P_DEFAULT);
      ASSERT_GE(a, 0);
      const hid_t at = H5Aget_type(a);
      EXPECT_EQ(H5Tget_class(at), H5T_STRING);
      std::string units(H5Tget_size(at), '\0');
      H5Aread(a, at, units.data());
      units.resize(std::strlen(units.c_str()));
      EXPECT_EQ(units, x.units);
      H5Tclose(at);
      H5Aclose(a);
      if (x.type == H5T_INTEGER)
        {
          std::vector<std::int64_t> v(n);
          H5Dread(set, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                  v.data());
          if (std::string(x.name) == "group")
            {
              // free spheres 0, the walls' 1 and 2
              EXPECT_EQ(*std::min_element(v.begin(), v.end()), 0);
              EXPECT_EQ(*std::max_element(v.begin(), v.end()), 2);
            }
          if (std::string(x.name) == "id")
            {
              std::sort(v.begin(), v.end());
              for (std::size_t i = 0; i < v.size(); ++i)
                EXPECT_EQ(v[i], static_cast<std::int64_t>(i));
            }
        }
      H5Sclose(space);
      H5Dclose(set);
    }
  for (const char *name : {"time", "box_and_offset"})
    EXPECT_GT(H5Aexists(f, name), 0) << name;
  H5Fclose(f);
  // ParaView reads the integers as integers
  const std::string xdmf = read(dir / "snapshots.xdmf");
  EXPECT_NE(xdmf.find("NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">"
                      "snapshot_000000000.h5:/id<"),
            std::string::npos);
  EXPECT_NE(xdmf.find("NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                      "snapshot_000000000.h5:/radius<"),
            std::string::npos);
}

TEST(DemCheckpoint, RestartAfterEndTimeKeepsSnapshotsAndSeries)
{
  // the whole run, and one that ends at step 200 (End time) and is then
  // continued to step 1000 in the same directory
  run_dem(long_scene("whole", " set Checkpoint file = " +
                                (work / "whole.ck").string() + "\n"),
          true);
  const std::string ck = " set Checkpoint file = " +
                         (work / "ended.ck").string() + "\n";
  run_dem(long_scene("ended", ck, 2e-5), true);
  EXPECT_EQ(snapshot_files(work / "ended").size(), 3u); // 0, 100, 200
  fs::copy_file(work / "ended.ck", work / "ended-restart.ck");
  run_dem(long_scene("ended", ck + " set Restart file = " +
                                (work / "ended-restart.ck").string() + "\n"),
          true);
  EXPECT_EQ(read(work / "whole" / "timeseries.csv"),
            read(work / "ended" / "timeseries.csv"));
  EXPECT_EQ(snapshot_files(work / "whole"), snapshot_files(work / "ended"));
  EXPECT_EQ(snapshot_files(work / "whole").size(), 11u);
  EXPECT_EQ(read(work / "whole" / "snapshots.xdmf"),
            read(work / "ended" / "snapshots.xdmf"));
  EXPECT_TRUE(read(work / "whole.ck") == read(work / "ended.ck"));
}

TEST(DemCheckpoint, KilledRunLeavesSeriesAndRestartKeepsSnapshots)
{
  // `shearzone dem` killed after its first checkpoint: its DIR.partial
  // holds the series and snapshots up to then; the restart in the same
  // directory from that checkpoint ends as the uninterrupted run
  // the build's executable (SHEARZONE_EXECUTABLE overrides it)
  const char *env = std::getenv("SHEARZONE_EXECUTABLE");
  const fs::path exe =
    env ? fs::path(env) :
          fs::read_symlink("/proc/self/exe").parent_path().parent_path() /
            "bin" / "shearzone";
  if (!fs::exists(exe))
    GTEST_SKIP() << exe << " is not built";
  fs::create_directories(work);
  run_dem(long_scene("reference", ""), true);
  const fs::path ck = work / "killed.ck", prm = work / "killed.prm";
  std::ofstream(prm) << long_scene("killed", " set Checkpoint file = " +
                                               ck.string() + "\n",
                                   1.) // far beyond what it reaches
                     << "subsection Run\n set Threads = 1\nend\n";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
    {
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      execl(exe.c_str(), exe.c_str(), "dem", prm.c_str(), nullptr);
      _exit(127);
    }
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(ck) &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(fs::exists(ck)) << "no checkpoint within 60 s";
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  const fs::path partial = work / "killed.partial";
  const std::string series = read(partial / "timeseries.csv");
  // the header and at least the rows up to the checkpoint (every 50 steps)
  EXPECT_EQ(series.compare(0, 12, "time,strain,"), 0) << series;
  EXPECT_GE(std::count(series.begin(), series.end(), '\n'), 1 + 5);
  EXPECT_EQ(series.back(), '\n');
  EXPECT_TRUE(fs::exists(partial / "snapshot_000000100.h5"));
  EXPECT_FALSE(fs::exists(work / "killed"));
  fs::copy_file(ck, work / "killed-restart.ck");
  run_dem(long_scene("killed", " set Checkpoint file = " + ck.string() +
                                 "\n set Restart file = " +
                                 (work / "killed-restart.ck").string() + "\n"),
          true);
  EXPECT_EQ(read(work / "reference" / "timeseries.csv"),
            read(work / "killed" / "timeseries.csv"));
  EXPECT_EQ(snapshot_files(work / "reference"),
            snapshot_files(work / "killed"));
  EXPECT_EQ(read(work / "reference" / "snapshots.xdmf"),
            read(work / "killed" / "snapshots.xdmf"));
  EXPECT_FALSE(fs::exists(partial));
  // a fresh run starts from an empty DIR.partial
  fs::create_directories(partial);
  std::ofstream(partial / "snapshot_000000900.h5") << "stale";
  run_dem(long_scene("killed", "", 2e-5), true);
  EXPECT_EQ(snapshot_files(work / "killed").size(), 3u);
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
