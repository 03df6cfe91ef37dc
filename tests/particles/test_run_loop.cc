// The driver loop shared by the DEM scenes, their output directory
// (RunOutput) and the registry of scenes.
#include <shearzone/common/errors.h>
#include <shearzone/particles/run_loop.h>
#include <shearzone/particles/scene.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace shearzone;
using namespace shearzone::particles;

TEST(SceneRegistry, EveryBoxWallsValueHasAScene)
{
  for (const char *name : {"none", "rough y", "split cylinder"})
    {
      const SceneType &s = scene_type(name);
      EXPECT_TRUE(static_cast<bool>(s.make_engine)) << name;
      EXPECT_TRUE(static_cast<bool>(s.run)) << name;
    }
  EXPECT_THROW(scene_type("no such scene"), InputError);
}

TEST(RunLoop, ChunksStopAtEveryOutputInterval)
{
  // from step 0: the sample at 10 comes first; then the cap; the last step
  EXPECT_EQ(steps_to_next_stop(0, 100, 1000, {10, 0, 25}), 10u);
  EXPECT_EQ(steps_to_next_stop(20, 100, 1000, {10, 0, 25}), 5u);
  EXPECT_EQ(steps_to_next_stop(0, 100, 3, {10}), 3u);
  EXPECT_EQ(steps_to_next_stop(95, 97, 1000, {10}), 2u);
  EXPECT_DOUBLE_EQ(RunLoop::time_to_go(0.75, 0.5, 10.), 10.);
  EXPECT_DOUBLE_EQ(RunLoop::time_to_go(0.5, 0.5, 10.), 0.);
}

TEST(RunLoop, OrderOfSamplesCheckpointsAndStops)
{
  DemParameters prm;
  prm.particles.number = 100;
  prm.pressure.pressure = 0.;
  Engine engine = make_set_up_engine(prm);
  const std::string file =
    (std::filesystem::temp_directory_path() / "run_loop_test.checkpoint").string();
  std::vector<std::string> events;
  RunSchedule schedule;
  schedule.checkpoint_steps = 4;
  RunLoop loop(engine, schedule, 7, file,
               [&]() {
                 events.push_back("save " + std::to_string(engine.steps()));
                 return std::string("state");
               },
               [](const std::string &) {});
  RunPhase phase;
  phase.finished = [&]() { return engine.steps() >= 10; };
  phase.steps = [](std::uint64_t) { return std::uint64_t{2}; };
  phase.after = [&]() {
    events.push_back("after " + std::to_string(engine.steps()));
    // done at step 8, a checkpoint step: no checkpoint there
    return engine.steps() == 8 ? StepOutcome::done : StepOutcome::go_on;
  };
  EXPECT_EQ(loop.run(phase), PhaseEnd::finished);
  EXPECT_EQ(events, (std::vector<std::string>{"after 2", "after 4", "save 4",
                                              "after 6", "after 8"}));
  events.clear();
  phase.after = [&]() {
    events.push_back("after " + std::to_string(engine.steps()));
    return StepOutcome::stop;
  };
  EXPECT_EQ(loop.run(phase), PhaseEnd::interrupted);
  EXPECT_EQ(events, (std::vector<std::string>{"after 10", "save 10"}));
  EXPECT_EQ(loop.steps_done(), 10u);
  Engine again = make_set_up_engine(prm);
  EXPECT_EQ(RunLoop::restore(again, file, 7), "state");
  EXPECT_EQ(again.steps(), 10u);
  EXPECT_THROW(RunLoop::restore(again, file, 8), InputError);
  // a loop made before its state is read counts only the steps it runs
  // itself in its rate
  Engine restarted = make_set_up_engine(prm);
  RunLoop continued(restarted, schedule, 7, file,
                    []() { return std::string("state"); },
                    [](const std::string &) {});
  RunLoop::restore(restarted, file, 7);
  RunPhase more;
  more.finished = [&]() { return restarted.steps() >= 13; };
  EXPECT_EQ(continued.run(more), PhaseEnd::finished);
  EXPECT_EQ(continued.steps(), 13u);
  EXPECT_EQ(continued.steps_done(), 3u);
  std::filesystem::remove(file);
}

TEST(RunLoop, OutputDirectoryWithParametersAndSummary)
{
  namespace fs = std::filesystem;
  const fs::path base = fs::temp_directory_path() / "run_loop_output_test";
  fs::remove_all(base);
  fs::remove_all(base.string() + ".partial");
  DemParameters prm;
  prm.particles.number = 50;
  prm.pressure.pressure = 0.;
  prm.output.directory = base.string();
  Engine engine = make_set_up_engine(prm);
  RunLoop loop(engine, RunSchedule(), 7, "", []() { return std::string(); },
               [](const std::string &) {});
  RunPhase phase;
  phase.finished = [&]() { return engine.steps() >= 5; };
  loop.run(phase);
  {
    // a fresh run: empty DIR.partial, no interrupted run continued
    RunOutput out(prm.output, false);
    EXPECT_FALSE(out.continued());
    EXPECT_EQ(out.path(), base.string() + ".partial");
    out.write_parameters("set x = 1\n");
    const nlohmann::json j =
      out.write_summary(loop, {{"spheres", 50}, {"final", {{"contacts", 3}}}});
    // the common keys, then the scene's
    for (const char *key : {"revision", "steps", "wall_seconds",
                            "particle_steps_per_second", "spheres", "final"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j.at("steps").get<std::uint64_t>(), 5u);
    EXPECT_EQ(j.size(), 6u);
    // an interruption: DIR.partial stays, with its summary
  }
  ASSERT_TRUE(fs::exists(base.string() + ".partial/summary.json"));
  {
    // the restart keeps DIR.partial; parameters.prm removes the summary
    RunOutput out(prm.output, true);
    EXPECT_TRUE(out.continued());
    EXPECT_TRUE(fs::exists(out.path() + "/parameters.prm"));
    out.write_parameters("set x = 2\n");
    EXPECT_FALSE(fs::exists(out.path() + "/summary.json"));
    const nlohmann::json j = out.write_summary(loop, {{"steps", 9}});
    EXPECT_EQ(j.at("steps").get<int>(), 9); // the scene's key wins
    out.commit();
  }
  EXPECT_TRUE(fs::exists(base / "summary.json"));
  EXPECT_TRUE(fs::exists(base / "parameters.prm"));
  EXPECT_FALSE(fs::exists(base.string() + ".partial"));
  const nlohmann::json j =
    nlohmann::json::parse(std::ifstream(base / "summary.json"));
  EXPECT_EQ(j.at("steps").get<int>(), 9);
  fs::remove_all(base);
}
