// The split cylinder with LAMMPS as its engine (Run/Engine = lammps): the
// deck run on 2 MPI processes and analysed into the native outputs, the
// same files and summary keys as the native run of the same parameters;
// the import of the deck (`shearzone dem --import-lammps`) gives the same
// results; LAMMPS's failures are reported, never written as results.
// Skipped, saying why, where `lmp` or `mpirun` is not on the PATH.
#include <gtest/gtest.h>

#include <shearzone/common/errors.h>
#include <shearzone/particles/cylinder.h>
#include <shearzone/particles/run.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace
{
  bool on_path(const std::string &program)
  {
    const char *path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    std::string d;
    while (std::getline(dirs, d, ':'))
      if (!d.empty() && fs::exists(fs::path(d) / program))
        return true;
    return false;
  }

  nlohmann::json read_json(const std::string &file)
  {
    std::ifstream in(file);
    nlohmann::json j;
    if (in)
      in >> j;
    return j;
  }

  std::string read_text(const std::string &file)
  {
    std::ifstream in(file);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  const std::string prm = SHEARZONE_SOURCE_DIR "/tests/prm/dem_cylinder_lammps.prm";
} // namespace

TEST(SplitCylinderLammps, TwoProcessesGiveTheNativeOutputs)
{
  if (!on_path("lmp") || !on_path("mpirun"))
    GTEST_SKIP() << "LAMMPS (`lmp`) or `mpirun` is not on the PATH "
                    "(Debian: lammps, openmpi-bin): the split cylinder "
                    "through LAMMPS is not tested";
  for (const char *d : {"dem-cylinder-lammps", "dem-cylinder-lammps-native",
                        "dem-cylinder-lammps-import"})
    fs::remove_all(d);
  testing::internal::CaptureStdout();
  shearzone::particles::run_dem(prm);
  const std::string log = testing::internal::GetCapturedStdout();
  std::cout << log;
  shearzone::particles::run_dem(prm, false,
                                {"Run/Engine=native",
                                 "Output/Directory=dem-cylinder-lammps-native"});
  const nlohmann::json l = read_json("dem-cylinder-lammps/summary.json"),
                       n = read_json("dem-cylinder-lammps-native/summary.json");
  ASSERT_FALSE(l.empty());
  ASSERT_FALSE(n.empty());
  // the native run's keys, the engine named
  std::set<std::string> kl, kn;
  for (const auto &[k, v] : l.items())
    kl.insert(k);
  for (const auto &[k, v] : n.items())
    kn.insert(k);
  EXPECT_EQ(kl, kn);
  EXPECT_EQ(l.at("engine"), "lammps");
  EXPECT_EQ(n.at("engine"), "native");
  EXPECT_EQ(l.at("processes").get<int>(), 2);
  EXPECT_EQ(l.at("spheres"), n.at("spheres"));
  EXPECT_EQ(l.at("wall_spheres"), n.at("wall_spheres"));
  EXPECT_EQ(l.at("samples"), n.at("samples"));
  // LAMMPS on 2 processes, as the log says
  EXPECT_NE(log.find("dem: LAMMPS on 2 process(es)"), std::string::npos) << log;
  EXPECT_NE(read_text("dem-cylinder-lammps/lammps/log.lammps")
              .find("on 2 procs for"),
            std::string::npos);
  // the servo holds p; the zone is there, in both materials
  EXPECT_NEAR(l.at("sigma_rr_over_p").get<double>(), 1., 0.05);
  EXPECT_TRUE(l.at("zone_crosses_interface").get<bool>());
  for (const char *k : {"phi1_deg", "phi2_deg", "centre_line_phi1_deg",
                        "centre_line_phi2_deg", "I_zone", "zone_friction1",
                        "zone_friction2"})
    EXPECT_TRUE(std::isfinite(l.at(k).get<double>())) << k;
  EXPECT_GT(l.at("I_zone").get<double>(), 0.);
  // the frictionless material flows at a lower friction than the other
  EXPECT_LT(l.at("zone_friction1").get<double>(),
            l.at("zone_friction2").get<double>());
  // the files of a native run
  for (const char *f : {"angles.csv", "fields.csv", "fields.h5", "fields.xdmf",
                        "timeseries.csv", "spheres.csv",
                        "spheres_shear_start.csv", "snapshot_start.h5",
                        "snapshot_end.h5", "snapshots.xdmf", "parameters.prm"})
    {
      EXPECT_TRUE(fs::exists(fs::path("dem-cylinder-lammps") / f)) << f;
      EXPECT_TRUE(fs::exists(fs::path("dem-cylinder-lammps-native") / f)) << f;
    }
  // the series: compression rows, then shear rows, time increasing
  {
    std::ifstream in("dem-cylinder-lammps/timeseries.csv");
    std::string line;
    std::getline(in, line);
    double last = 0.;
    std::size_t compress = 0, shear = 0;
    while (std::getline(in, line))
      {
        const double t = std::stod(line.substr(0, line.find(',')));
        EXPECT_GT(t, last) << line;
        last = t;
        compress += line.find(",compress,") != std::string::npos;
        shear += line.find(",shear,") != std::string::npos;
        if (line.find(",compress,") != std::string::npos)
          EXPECT_EQ(shear, 0u) << "a compression row after the shear";
      }
    EXPECT_GT(compress, 10u);
    EXPECT_GT(shear, 10u);
  }

  // the deck analysed again, as one that ran elsewhere: the same results
  shearzone::particles::import_lammps_cylinder(
    "dem-cylinder-lammps/lammps",
    {"Output/Directory=dem-cylinder-lammps-import"});
  const nlohmann::json im = read_json("dem-cylinder-lammps-import/summary.json");
  ASSERT_FALSE(im.empty());
  for (const char *k : {"phi1_deg", "phi2_deg", "phi1_deg_err",
                        "centre_line_phi1_deg", "centre_line_phi2_deg",
                        "zone_friction1", "zone_friction2", "I_zone",
                        "sigma_rr_over_p", "R_over_Rmin", "samples", "steps"})
    EXPECT_EQ(im.at(k), l.at(k)) << k;
  EXPECT_EQ(read_text("dem-cylinder-lammps-import/fields.csv"),
            read_text("dem-cylinder-lammps/fields.csv"));
  EXPECT_EQ(read_text("dem-cylinder-lammps-import/timeseries.csv"),
            read_text("dem-cylinder-lammps/timeseries.csv"));
  // the output may not hold the deck (the staged directory would move it)
  EXPECT_THROW(shearzone::particles::import_lammps_cylinder(
                 "dem-cylinder-lammps/lammps",
                 {"Output/Directory=dem-cylinder-lammps"}),
               shearzone::InputError);
}

// Failures: a deck that LAMMPS cannot run (its executable missing, an
// error inside the run, a truncated dump) is reported as a numerical
// failure and leaves no summary; bad engine settings are refused before
// any output.
TEST(SplitCylinderLammps, FailuresAreReported)
{
  for (const char *d :
       {"dem-lammps-refused", "dem-lammps-refused.partial", "dem-lammps-deck",
        "dem-lammps-deck-import.partial", "dem-lammps-x.partial"})
    fs::remove_all(d);
  const auto refused = [&](const std::vector<std::string> &set,
                           const std::string &word) {
    try
      {
        shearzone::particles::run_dem(prm, false, set);
      }
    catch (const shearzone::InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find(word), std::string::npos)
          << e.what();
        return;
      }
    ADD_FAILURE() << "accepted: " << set.front();
  };
  refused({"Box/Walls=none", "Contact/Friction=0.5",
           "Output/Directory=dem-lammps-refused"},
          "Engine");
  refused({"Split cylinder/Compressed state=x.compressed",
           "Output/Directory=dem-lammps-refused"},
          "Compressed state");
  refused({"Run/LAMMPS command= ", "Output/Directory=dem-lammps-refused"},
          "LAMMPS command");
  EXPECT_FALSE(fs::exists("dem-lammps-refused"));
  EXPECT_FALSE(fs::exists("dem-lammps-refused.partial"));

  // no such executable: a failure, no summary
  fs::remove_all("dem-lammps-missing.partial");
  EXPECT_THROW(shearzone::particles::run_dem(
                 prm, false,
                 {"Run/LAMMPS command=/nonexistent/lmp", "Run/Processes=1",
                  "Output/Directory=dem-lammps-missing"}),
               shearzone::NumericalFailure);
  EXPECT_FALSE(fs::exists("dem-lammps-missing/summary.json"));
  EXPECT_FALSE(fs::exists("dem-lammps-missing.partial/summary.json"));

  // the deck only, then an import of its log with an ERROR line and a
  // truncated dump: refused, saying what LAMMPS reported
  fs::remove_all("dem-lammps-deck");
  shearzone::particles::run_dem(prm, false,
                                {"Run/LAMMPS command=none",
                                 "Output/Directory=dem-lammps-deck"});
  ASSERT_TRUE(fs::exists("dem-lammps-deck/lammps/in.lammps"));
  ASSERT_TRUE(fs::exists("dem-lammps-deck/lammps/system.data"));
  EXPECT_FALSE(fs::exists("dem-lammps-deck/summary.json"));
  EXPECT_NE(read_text("dem-lammps-deck/lammps/in.lammps")
              .find("mpirun -np N lmp -in in.lammps"),
            std::string::npos);
  std::ofstream("dem-lammps-deck/lammps/log.lammps")
    << "shearzone: compressed step 100 time 0.01 radius 0.01 sigma 100\n"
       "ERROR: Lost atoms: original 730 current 729 (src/thermo.cpp:439)\n";
  try
    {
      shearzone::particles::import_lammps_cylinder(
        "dem-lammps-deck/lammps", {"Output/Directory=dem-lammps-deck-import"});
      ADD_FAILURE() << "a failed LAMMPS run was imported";
    }
  catch (const shearzone::NumericalFailure &e)
    {
      EXPECT_NE(std::string(e.what()).find("Lost atoms"), std::string::npos)
        << e.what();
    }
  EXPECT_FALSE(fs::exists("dem-lammps-deck-import/summary.json"));
  EXPECT_FALSE(fs::exists("dem-lammps-deck-import.partial/summary.json"));
  // an import from a directory that is no deck
  EXPECT_THROW(shearzone::particles::import_lammps_cylinder(
                 "dem-lammps-deck", {"Output/Directory=dem-lammps-x"}),
               shearzone::InputError);
}
