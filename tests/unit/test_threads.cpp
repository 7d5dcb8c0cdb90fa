// Threads share a step without changing its result: the thread team itself, and a pile and a
// tapping run stepped with 1, 2 (and 3) threads compared bit for bit.
#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "engine/dynamics/thread_team.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/tapping.h"

namespace edwards {
namespace {

TEST(ThreadTeam, EveryMemberRunsEachTaskOnceAndTheCallerWaitsForAll) {
  for (int size : {1, 2, 3, 5}) {
    ThreadTeam team(size);
    ASSERT_EQ(team.size(), size);
    std::vector<int> runs(static_cast<std::size_t>(size), 0);
    std::atomic<long> total{0};
    for (int task = 0; task < 300; ++task) {
      team.run([&](int m) {
        ++runs[static_cast<std::size_t>(m)];
        total.fetch_add(m + 1, std::memory_order_relaxed);
      });
      // All members are done when run returns: their counts are complete.
      ASSERT_EQ(total.load(), static_cast<long>(task + 1) * size * (size + 1) / 2);
    }
    for (int r : runs) EXPECT_EQ(r, 300);
  }
  EXPECT_THROW(ThreadTeam(0), std::invalid_argument);
}

// 2 x `half` grains; the tapping tests use few, so that a two-thread team on a loaded
// machine still finishes quickly.
Scene pile_scene(int threads, int half = 20) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "name": "threads", "seed": 5, "box": {"width": 0.15, "height": null},
    "grains": [{"count": 20, "sides": 10, "circumradius": 0.009},
               {"count": 20, "sides": 10, "circumradius": 0.00636}],
    "time_step": 5e-5, "integrator": "verlet",
    "protocol": {"kind": "negative_g", "pulse_accel": 20, "pulse_duration": 0.1,
                 "period": 0.4, "taps": 2, "settle": "adaptive", "preparation_time": 0.8},
    "measure": {"stress": true, "test_volume": {"x": 0.03, "y": 0.01, "size": 0.08}}
  })");
  j["grains"][0]["count"] = half;
  j["grains"][1]["count"] = half;
  Scene s = parse_scene(j);
  s.threads = threads;
  return s;
}

// A pouring pile: many contacts appear, slide and end; the broad phase rebuilds often.
TEST(Threads, APouringPileIsTheSameBitForBitWithAnyThreadCount) {
  std::vector<World> worlds;
  for (int t : {1, 2, 3}) worlds.push_back(build_world(pile_scene(t, 60)));
  const Scene scene = pile_scene(1, 60);
  for (int k = 0; k < 2500; ++k) {
    for (World& w : worlds) w.step(scene.gravity);
  }
  ASSERT_GT(worlds[0].touching_contact_count(), 100);
  for (std::size_t t = 1; t < worlds.size(); ++t) {
    for (std::size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(worlds[0].integrator_state().r[k], worlds[t].integrator_state().r[k])
          << "derivative " << k << ", " << t + 1 << " threads";
    }
    const World::Snapshot a = worlds[0].snapshot();
    const World::Snapshot b = worlds[t].snapshot();
    ASSERT_EQ(a.histories.size(), b.histories.size());
    for (std::size_t c = 0; c < a.histories.size(); ++c) {
      EXPECT_EQ(a.histories[c].first.key(), b.histories[c].first.key());
      EXPECT_EQ(a.histories[c].second.spring, b.histories[c].second.spring);
    }
  }
}

class Taps : public TapSink {
 public:
  void on_tap(const TapRecord& tap) override { taps.push_back(tap); }
  void on_checkpoint(std::int32_t, const std::string& blob) override { last_checkpoint = blob; }
  std::vector<TapRecord> taps;
  std::string last_checkpoint;
};

TEST(Threads, ATappingRunGivesTheSameSeriesAndCheckpointsWithAnyThreadCount) {
  std::vector<Taps> sinks(2);
  for (int t = 1; t <= 2; ++t) {
    const Scene scene = pile_scene(t);
    World w = build_world(scene);
    TappingRun run(scene, w);
    TappingOptions o;
    o.sinks = {&sinks[static_cast<std::size_t>(t - 1)]};
    ASSERT_EQ(run.run(o), RunOutcome::kFinished);
  }
  ASSERT_EQ(sinks[0].taps.size(), 2U);
  for (std::size_t t = 1; t < sinks.size(); ++t) {
    for (std::size_t k = 0; k < sinks[0].taps.size(); ++k) {
      const TapRecord& a = sinks[0].taps[k];
      const TapRecord& b = sinks[t].taps[k];
      EXPECT_EQ(a.phi, b.phi) << "tap " << k + 1 << ", " << t + 1 << " threads";
      EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
      EXPECT_EQ(a.stress, b.stress);
      EXPECT_EQ(a.steps, b.steps);
    }
    EXPECT_EQ(sinks[0].last_checkpoint, sinks[t].last_checkpoint);
  }
}

// The broad phase's margin, like the thread count, is a speed setting: a pair's spring is reset
// whenever the pair is apart and every touching pair is a candidate at any margin, so the
// margin decides only how often the candidates are listed again.
TEST(BroadPhaseMargin, ChangesNoResultOnlyHowOftenTheCandidatesAreRebuilt) {
  const Scene scene = pile_scene(1, 60);
  std::vector<World> worlds;
  for (double margin : {0.05, 0.3, 1.0}) {
    BuildOptions options;
    options.broad_phase_margin_fraction = margin;
    worlds.push_back(build_world(scene, options));
  }
  for (int k = 0; k < 2500; ++k) {
    for (World& w : worlds) w.step(scene.gravity);
  }
  ASSERT_GT(worlds[0].touching_contact_count(), 100);
  EXPECT_GT(worlds[0].broad_phase_rebuilds(), 2 * worlds[1].broad_phase_rebuilds());
  EXPECT_GT(worlds[1].broad_phase_rebuilds(), worlds[2].broad_phase_rebuilds());
  for (std::size_t m = 1; m < worlds.size(); ++m) {
    for (std::size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(worlds[0].integrator_state().r[k], worlds[m].integrator_state().r[k])
          << "derivative " << k << ", margin " << m;
    }
    const World::Snapshot a = worlds[0].snapshot();
    const World::Snapshot b = worlds[m].snapshot();
    ASSERT_EQ(a.histories.size(), b.histories.size());
    for (std::size_t c = 0; c < a.histories.size(); ++c) {
      EXPECT_EQ(a.histories[c].first.key(), b.histories[c].first.key());
      EXPECT_EQ(a.histories[c].second.spring, b.histories[c].second.spring);
    }
  }
  // And a tapping run: the same taps and the same checkpoint bytes.
  std::vector<Taps> sinks(2);
  const double margins[] = {0.1, 0.6};
  for (std::size_t m = 0; m < 2; ++m) {
    const Scene tapping = pile_scene(1);
    BuildOptions options;
    options.broad_phase_margin_fraction = margins[m];
    World w = build_world(tapping, options);
    TappingRun run(tapping, w);
    TappingOptions o;
    o.sinks = {&sinks[m]};
    ASSERT_EQ(run.run(o), RunOutcome::kFinished);
  }
  ASSERT_EQ(sinks[0].taps.size(), 2U);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(sinks[0].taps[k].phi, sinks[1].taps[k].phi) << "tap " << k + 1;
    EXPECT_EQ(sinks[0].taps[k].stress, sinks[1].taps[k].stress);
  }
  EXPECT_EQ(sinks[0].last_checkpoint, sinks[1].last_checkpoint);
}

TEST(Threads, ARunStoppedWithOneThreadAndResumedWithTwoGivesTheUninterruptedSeries) {
  Taps whole;
  {
    const Scene scene = pile_scene(1);
    World w = build_world(scene);
    TappingRun run(scene, w);
    TappingOptions o;
    o.sinks = {&whole};
    ASSERT_EQ(run.run(o), RunOutcome::kFinished);
  }
  // Stop one thread's run inside tap 2 and go on with two threads.
  const Scene one = pile_scene(1);
  World w1 = build_world(one);
  TappingRun first(one, w1);
  std::atomic<bool> stop{false};
  Taps part;
  TappingOptions o;
  o.sinks = {&part};
  o.stop = &stop;
  o.progress_every = 500;
  o.on_progress = [&] {
    if (first.taps_done() >= 1) stop = true;
  };
  ASSERT_EQ(first.run(o), RunOutcome::kStopped);
  const Scene two = pile_scene(2);
  World w2 = build_world(two);
  TappingRun second(two, w2);
  second.restore(decode_checkpoint(part.last_checkpoint));
  TappingOptions rest;
  rest.sinks = {&part};
  ASSERT_EQ(second.run(rest), RunOutcome::kFinished);
  ASSERT_EQ(part.taps.size(), whole.taps.size());
  for (std::size_t k = 0; k < whole.taps.size(); ++k) {
    EXPECT_EQ(part.taps[k].phi, whole.taps[k].phi) << "tap " << k + 1;
    EXPECT_EQ(part.taps[k].steps, whole.taps[k].steps);
  }
}

TEST(Threads, AThreadCountOutOfRangeIsASceneErrorNamingThreads) {
  nlohmann::json j = pile_scene(1).source;
  j["threads"] = 0;
  try {
    parse_scene(j);
    FAIL() << "threads = 0 accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "threads");
  }
}

}  // namespace
}  // namespace edwards
