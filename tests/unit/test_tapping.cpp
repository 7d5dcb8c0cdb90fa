// The experiment layer: measurements on hand-built configurations, small tapping runs,
// reproducibility, resume, adaptive settling.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/measurement.h"
#include "engine/experiment/tapping.h"

namespace edwards {
namespace {

constexpr double kPi = std::numbers::pi;

// Squares of side a = r sqrt(2) at angle pi/4 are axis-aligned: exact areas by hand.
TEST(Measurement, PhiOfAxisAlignedSquaresIsTheirAreaInsideTheSquare) {
  WorldConfig c;
  World w(c);
  const double r = 0.01;
  const double a = r * std::sqrt(2.0);
  const int sq = w.add_regular_shape(4, r);
  // Test square [0, 0.1]^2; left half [0, 0.05], right half [0.05, 0.1].
  w.add_body(sq, {0.02, 0.02}, kPi / 4, {}, 0.0);  // inside, left
  w.add_body(sq, {0.08, 0.08}, kPi / 4, {}, 0.0);  // inside, right
  w.add_body(sq, {0.05, 0.5}, kPi / 4, {}, 0.0);   // far outside
  w.add_body(sq, {0.10, 0.03}, kPi / 4, {}, 0.0);  // half outside the right edge
  w.add_body(sq, {0.05, 0.06}, kPi / 4, {}, 0.0);  // straddles the two halves
  const VolumeFraction phi = measure_volume_fraction(w, TestVolume{0.0, 0.0, 0.1});
  const double area = a * a;
  EXPECT_NEAR(phi.phi, (2.0 * area + 0.5 * area + area) / 0.01, 1e-14);
  EXPECT_NEAR(phi.phi_left, (area + 0.5 * area) / 0.005, 1e-14);
  EXPECT_NEAR(phi.phi_right, (area + 0.5 * area + 0.5 * area) / 0.005, 1e-14);
}

TEST(Measurement, StressOfAStaticStackIsMinusWeightTimesHeights) {
  // Two squares stacked on the floor. Summed over both grains, S_yy = sum_p sum_c (s-x_p)_y f_y
  // = -m g (y1 + y2) whatever the contact points are (each internal force appears twice, the
  // floor carries 2 m g at y = 0); S_xx, S_xy vanish at rest.
  WorldConfig c;
  c.integrator = IntegratorKind::kVerlet;
  c.time_step = 5e-5;  // 100000 steps: 5 s, time to come to rest
  World w(c);
  w.add_wall({-1.0, -0.05}, {1.0, 0.0});
  const double r = 0.01;
  const double half = r * std::sqrt(0.5);
  const int sq = w.add_regular_shape(4, r);
  w.add_body(sq, {0.0, half}, kPi / 4, {}, 0.0);
  w.add_body(sq, {0.0, 3.0 * half + 1e-4}, kPi / 4, {}, 0.0);
  for (int k = 0; k < 100000; ++k) w.step({0.0, -9.81});
  ASSERT_LT(w.kinetic_energy(), 1e-14);
  const double mg = w.shape(0).mass * 9.81;
  const auto s = measure_stress(w, TestVolume{-0.5, -0.5, 1.0});
  const double expected = -mg * (w.position(0).y + w.position(1).y);
  // At rest to 1e-14 J: the residual accelerations bound the error to ~1e-6 relative.
  EXPECT_NEAR(s[3], expected, 1e-5 * std::abs(expected));
  EXPECT_NEAR(s[0], 0.0, 1e-6 * std::abs(expected));
  EXPECT_NEAR(s[1], 0.0, 1e-5 * std::abs(expected));
  // Only the top grain in the square: S_yy = (s - x_2)_y m g with the contact on the line
  // between them.
  const auto top = measure_stress(w, TestVolume{-0.5, 2.0 * half, 1.0});
  EXPECT_LT(top[3], 0.0);
  EXPECT_GT(top[3], -mg * 1.1 * half);
}

TEST(Measurement, SegregationCountsAreCumulative) {
  WorldConfig c;
  World w(c);
  const int small = w.add_regular_shape(10, 0.005);
  const int large = w.add_regular_shape(10, 0.01);
  w.add_body(small, {0.0, 0.005}, 0.0, {}, 0.0);
  w.add_body(large, {0.1, 0.01}, 0.0, {}, 0.0);
  w.add_body(small, {0.2, 0.035}, 0.0, {}, 0.0);
  const SegregationProfile p = measure_segregation(w);
  ASSERT_EQ(p.heights.size(), 3u);  // 0, 0.02, 0.04 (d = 0.02, top 0.04)
  EXPECT_EQ(p.small_below, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(p.large_below, (std::vector<std::int32_t>{0, 1, 1}));
}

// A small tapping scene: 40 grains, short taps, Verlet at the paper's 5e-5 s.
Scene small_tapping(SettleMode settle) {
  Scene s;
  s.name = "small-tapping";
  s.seed = 3;
  s.box = BoxSpec{};
  s.box->width = 0.12;
  s.grains = {GrainGroup{20, 10, 0.009}, GrainGroup{20, 10, 0.00636}};
  s.integrator = IntegratorKind::kVerlet;
  s.time_step = 5e-5;
  s.protocol.kind = ProtocolKind::kNegativeG;
  s.protocol.pulse_accel = 15.0;
  s.protocol.pulse_duration = 0.05;
  s.protocol.period = 1.0;
  s.protocol.taps = 4;
  s.protocol.settle = settle;
  s.protocol.preparation_time = 1.5;
  s.measure.test_volume = TestVolume{0.02, 0.02, 0.06};
  s.measure.stress = true;
  return s;
}

class CollectingSink : public TapSink {
 public:
  void on_tap(const TapRecord& tap) override { taps.push_back(tap); }
  void on_checkpoint(std::int32_t tap, const std::string& blob) override {
    checkpoints.emplace_back(tap, blob);
  }
  std::vector<TapRecord> taps;
  std::vector<std::pair<std::int32_t, std::string>> checkpoints;
};

void expect_same_taps(const std::vector<TapRecord>& a, const std::vector<TapRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].tap, b[k].tap);
    EXPECT_EQ(a[k].phi, b[k].phi) << "tap " << a[k].tap;  // bit for bit
    EXPECT_EQ(a[k].phi_left, b[k].phi_left);
    EXPECT_EQ(a[k].kinetic_energy, b[k].kinetic_energy);
    EXPECT_EQ(a[k].at_rest, b[k].at_rest);
    EXPECT_EQ(a[k].stress, b[k].stress);
    EXPECT_EQ(a[k].steps, b[k].steps);
  }
}

std::vector<TapRecord> run_all(Scene scene, CollectingSink& sink, int checkpoint_every) {
  scene.checkpoint_every = checkpoint_every;
  World w = build_world(scene);
  TappingRun run(scene, w);
  TappingOptions o;
  o.sinks = {&sink};
  EXPECT_EQ(run.run(o), RunOutcome::kFinished);
  return sink.taps;
}

TEST(Tapping, ASmallRunGivesTheSameTapSeriesTwice) {
  const Scene scene = small_tapping(SettleMode::kFixed);
  CollectingSink a;
  CollectingSink b;
  const auto first = run_all(scene, a, 2);
  const auto second = run_all(scene, b, 2);
  ASSERT_EQ(first.size(), 4u);
  expect_same_taps(first, second);
  for (const TapRecord& t : first) {
    EXPECT_GT(t.phi, 0.6);
    EXPECT_LT(t.phi, 0.9);
    EXPECT_NEAR(t.relaxation_time, 0.95, 1e-9);
    ASSERT_TRUE(t.stress.has_value());
    EXPECT_LT((*t.stress)[3], 0.0);  // compressed under gravity
  }
  // The pulse changes the packing: the series is not constant.
  EXPECT_NE(first[0].phi, first[3].phi);
  // Checkpoints: after the preparation (0), then after taps 2 and 4.
  ASSERT_EQ(a.checkpoints.size(), 3u);
  EXPECT_EQ(a.checkpoints[0].first, 0);
  EXPECT_EQ(a.checkpoints[2].first, 4);
}

TEST(Tapping, ResumedFromACheckpointGivesExactlyTheUninterruptedSeries) {
  const Scene scene = small_tapping(SettleMode::kFixed);
  CollectingSink whole;
  const auto reference = run_all(scene, whole, 2);
  // Resume from the checkpoint after tap 2 in a fresh world.
  const auto& [tap, blob] = whole.checkpoints[1];
  ASSERT_EQ(tap, 2);
  World w = build_world(scene);
  TappingRun run(scene, w);
  run.restore(decode_checkpoint(blob));
  CollectingSink rest;
  TappingOptions o;
  o.sinks = {&rest};
  EXPECT_EQ(run.run(o), RunOutcome::kFinished);
  ASSERT_EQ(rest.taps.size(), 2u);
  expect_same_taps(rest.taps, {reference[2], reference[3]});
}

TEST(Tapping, StoppedInsideATapAndResumedGivesExactlyTheUninterruptedSeries) {
  const Scene scene = small_tapping(SettleMode::kFixed);
  CollectingSink whole;
  const auto reference = run_all(scene, whole, 10);
  // Stop in the middle of tap 2 (preparation ~1.5 s, taps 1 s each at 20000 steps).
  World w = build_world(scene);
  TappingRun run(scene, w);
  std::atomic<bool> stop{false};
  CollectingSink first;
  TappingOptions o;
  o.sinks = {&first};
  o.stop = &stop;
  o.progress_every = 1000;
  o.on_progress = [&] {
    if (w.step_count() >= 30000 + 20000 + 7000 && run.taps_done() >= 1) stop = true;
  };
  ASSERT_EQ(run.run(o), RunOutcome::kStopped);
  ASSERT_FALSE(first.checkpoints.empty());
  const Checkpoint c = decode_checkpoint(first.checkpoints.back().second);
  EXPECT_GT(c.phase_step, 0);  // inside a tap
  World w2 = build_world(scene);
  TappingRun resumed(scene, w2);
  resumed.restore(c);
  CollectingSink second;
  TappingOptions o2;
  o2.sinks = {&second};
  ASSERT_EQ(resumed.run(o2), RunOutcome::kFinished);
  std::vector<TapRecord> all = first.taps;
  all.insert(all.end(), second.taps.begin(), second.taps.end());
  expect_same_taps(all, reference);
}

TEST(Tapping, CancelEndsAtTheNextTapBoundaryAndKeepsTheTaps) {
  const Scene scene = small_tapping(SettleMode::kFixed);
  World w = build_world(scene);
  TappingRun run(scene, w);
  std::atomic<bool> cancel{false};
  CollectingSink sink;
  TappingOptions o;
  o.sinks = {&sink};
  o.cancel = &cancel;
  o.on_tap = [&](const TapRecord& t) {
    if (t.tap == 1) cancel = true;
  };
  // Set during tap 1's measurement: the run ends right after it, with a checkpoint.
  EXPECT_EQ(run.run(o), RunOutcome::kCancelled);
  EXPECT_EQ(run.taps_done(), 1);
  ASSERT_EQ(sink.taps.size(), 1u);
  EXPECT_EQ(decode_checkpoint(sink.checkpoints.back().second).phase_step, 0);
}

TEST(Tapping, AdaptiveSettlingNeverMeasuresAMovingPile) {
  Scene scene = small_tapping(SettleMode::kAdaptive);
  scene.protocol.taps = 5;
  CollectingSink sink;
  World w = build_world(scene);
  TappingRun run(scene, w);
  TappingOptions o;
  o.sinks = {&sink};
  ASSERT_EQ(run.run(o), RunOutcome::kFinished);
  ASSERT_EQ(sink.taps.size(), 5u);
  double total_mass = 0.0;
  for (int i = 0; i < w.body_count(); ++i) total_mass += w.shape(i).mass;
  for (const TapRecord& t : sink.taps) {
    // Either the rest criterion held, or the relaxation ran its whole period and says so.
    if (t.relaxation_time < 0.95 - 1e-9) {
      EXPECT_TRUE(t.at_rest) << "tap " << t.tap;
    }
    if (t.at_rest) {
      EXPECT_LT(std::sqrt(2.0 * t.kinetic_energy / total_mass), scene.protocol.rest_speed);
    }
  }
  // Adaptive relaxation is never longer than the fixed one.
  EXPECT_LE(run.relaxation_steps(), 5u * 19000u);
}

TEST(Tapping, MaxRelaxationLetsAdaptiveTapsRunPastThePeriodUntilRest) {
  // A period far too short to come to rest: every tap ends at its 0.25 s limit, some moving.
  Scene scene = small_tapping(SettleMode::kAdaptive);
  scene.protocol.period = 0.3;
  scene.protocol.taps = 3;
  CollectingSink cut;
  run_all(scene, cut, 10);
  ASSERT_EQ(cut.taps.size(), 3u);
  bool any_moving = false;
  for (const TapRecord& t : cut.taps) {
    EXPECT_NEAR(t.relaxation_time, 0.25, 1e-9);
    any_moving |= !t.at_rest;
  }
  EXPECT_TRUE(any_moving);
  // With max_relaxation the same taps go on until the rest check holds (or the limit).
  scene.protocol.max_relaxation = 4.0;
  CollectingSink rested;
  run_all(scene, rested, 10);
  ASSERT_EQ(rested.taps.size(), 3u);
  int at_rest = 0;
  for (const TapRecord& t : rested.taps) {
    std::printf("max_relaxation 4 s: tap %d relaxed %.2f s, at rest %d\n", t.tap, t.relaxation_time,
                t.at_rest ? 1 : 0);
    EXPECT_GT(t.relaxation_time, 0.25) << "tap " << t.tap;
    EXPECT_LE(t.relaxation_time, 4.0 + 1e-9) << "tap " << t.tap;
    if (t.relaxation_time < 4.0 - 1e-9) {
      EXPECT_TRUE(t.at_rest) << "tap " << t.tap;
    }
    at_rest += t.at_rest ? 1 : 0;
  }
  EXPECT_GE(at_rest, 2);
}

TEST(Checkpoint, EncodingRoundTripsAndRejectsDamage) {
  Checkpoint c;
  c.world.state.resize(6);
  c.world.state.r[3][2] = 1.25e-17;
  c.world.histories = {{BodyPair{0, 1}, ContactHistory{0.5, -2.0}}};
  c.world.time = 1.5;
  c.world.steps = 30000;
  c.taps_done = 7;
  c.prepared = true;
  c.phase_step = 123;
  c.last_check_phi = 0.8125;
  c.prepared_at_rest = false;
  const std::string blob = encode_checkpoint(c);
  const Checkpoint d = decode_checkpoint(blob);
  EXPECT_EQ(d.world.state.r[3], c.world.state.r[3]);
  EXPECT_EQ(d.world.histories[0].second.previous_tangential_speed, -2.0);
  EXPECT_EQ(d.taps_done, 7);
  EXPECT_EQ(d.phase_step, 123);
  EXPECT_EQ(d.prepared_at_rest, std::optional<bool>(false));
  std::string damaged = blob;
  damaged[20] ^= 1;
  EXPECT_THROW(decode_checkpoint(damaged), std::invalid_argument);
  EXPECT_THROW(decode_checkpoint(blob.substr(0, blob.size() - 3)), std::invalid_argument);
  EXPECT_THROW(decode_checkpoint("not a checkpoint"), std::invalid_argument);
  std::string future = blob;
  future[7] = '4';
  EXPECT_THROW(decode_checkpoint(future), std::invalid_argument);
}

// FNV-1a as the checkpoint format defines it, to write a blob of format 2 by hand.
std::uint64_t fnv1a(std::string_view data) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : data) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  return h;
}

TEST(Checkpoint, FormatTwoStillDecodesWithThePreparationOutcomeUnknown) {
  // Campaign data in the repository hold format-2 checkpoints: the same fields, then the
  // state of a random generator (a length-prefixed string) where format 3 has one byte.
  Checkpoint c;
  c.world.state.resize(3);
  c.world.state.r[0][1] = 0.25;
  c.taps_done = 4;
  c.prepared = true;
  c.prepared_at_rest = true;
  c.phase_step = 9;
  std::string v3 = encode_checkpoint(c);
  std::string body = v3.substr(0, v3.size() - 9);  // drop the outcome byte and checksum
  body[7] = '2';
  const std::string state = "12345 678";
  const std::uint64_t size = state.size();
  body.append(reinterpret_cast<const char*>(&size), sizeof(size));
  body += state;
  const std::uint64_t sum = fnv1a(body);
  body.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
  const Checkpoint d = decode_checkpoint(body);
  EXPECT_EQ(d.world.state.r[0][1], 0.25);
  EXPECT_EQ(d.taps_done, 4);
  EXPECT_EQ(d.phase_step, 9);
  EXPECT_TRUE(d.prepared);
  EXPECT_FALSE(d.prepared_at_rest.has_value());
}

TEST(Tapping, ARestoredRunReportsHowItsPreparationEnded) {
  // A preparation far too short to come to rest: it ends at its time limit, and a run resumed
  // from a later checkpoint must say so (it used to report "ended at rest").
  Scene scene = small_tapping(SettleMode::kFixed);
  scene.protocol.preparation_time = 0.05;
  scene.protocol.taps = 2;
  scene.checkpoint_every = 1;
  World w = build_world(scene);
  TappingRun run(scene, w);
  CollectingSink sink;
  TappingOptions o;
  o.sinks = {&sink};
  ASSERT_EQ(run.run(o), RunOutcome::kFinished);
  ASSERT_EQ(run.prepared_at_rest(), std::optional<bool>(false));
  World w2 = build_world(scene);
  TappingRun resumed(scene, w2);
  resumed.restore(decode_checkpoint(sink.checkpoints.back().second));
  EXPECT_EQ(resumed.taps_done(), 2);
  EXPECT_EQ(resumed.prepared_at_rest(), std::optional<bool>(false));
}

TEST(Tapping, CancelDuringThePreparationEndsItAtOnce) {
  const Scene scene = small_tapping(SettleMode::kFixed);
  World w = build_world(scene);
  TappingRun run(scene, w);
  std::atomic<bool> cancel{false};
  CollectingSink sink;
  TappingOptions o;
  o.sinks = {&sink};
  o.cancel = &cancel;
  o.progress_every = 100;
  o.on_progress = [&] { cancel = true; };  // after 100 steps of pouring
  EXPECT_EQ(run.run(o), RunOutcome::kCancelled);
  EXPECT_FALSE(run.prepared());
  EXPECT_EQ(run.taps_done(), 0);
  EXPECT_TRUE(sink.taps.empty());
  EXPECT_EQ(w.step_count(), 101u);  // the step after the flag was set, not 1.5 s of settling
  ASSERT_EQ(sink.checkpoints.size(), 1u);
  EXPECT_FALSE(decode_checkpoint(sink.checkpoints.back().second).prepared);
}

}  // namespace
}  // namespace edwards
