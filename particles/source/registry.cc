#include <shearzone/common/errors.h>
#include <shearzone/particles/cylinder.h>
#include <shearzone/particles/run.h>
#include <shearzone/particles/scene.h>

#include <map>

namespace shearzone::particles
{
  namespace
  {
    /// Every scene of `shearzone dem` by its `Box/Walls` value: the one
    /// place where a scene's name meets its engine and its driver.
    const std::map<std::string, SceneType> &scenes()
    {
      static const std::map<std::string, SceneType> table{
        {"none",
         {[](const DemParameters &prm) { return make_box_engine(prm, false); },
          run_box}},
        {"rough y",
         {[](const DemParameters &prm) { return make_box_engine(prm, true); },
          run_box}},
        {"split cylinder", {make_split_cylinder_engine, run_split_cylinder}}};
      return table;
    }
  } // namespace

  const SceneType &scene_type(const std::string &walls)
  {
    const auto &table = scenes();
    const auto it = table.find(walls);
    if (it == table.end())
      {
        std::string names;
        for (const auto &[name, scene] : table)
          names += (names.empty() ? "'" : ", '") + name + "'";
        throw InputError("No scene is named '" + walls + "' (Box/Walls). "
                         "Fix: one of " + names + ".");
      }
    return it->second;
  }
} // namespace shearzone::particles
