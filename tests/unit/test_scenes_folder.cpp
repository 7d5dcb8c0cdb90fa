// Every scene shipped in scenes/ parses and builds (placement, time-step and stability checks).
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/experiment/build_world.h"

namespace edwards {
namespace {

TEST(ScenesFolder, EveryShippedSceneParsesAndBuilds) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(std::string(EDWARDS_SOURCE_DIR) + "/scenes")) {
    const std::string path = entry.path().string();
    if (entry.path().extension() != ".json" || path.find(".sweep.") != std::string::npos) continue;
    SCOPED_TRACE(path);
    EXPECT_NO_THROW({
      const Scene s = load_scene_file(path);
      const World w = build_world(s);
      EXPECT_EQ(w.body_count(), total_grain_count(s));
    });
    ++count;
  }
  EXPECT_GT(count, 30);
}

}  // namespace
}  // namespace edwards
