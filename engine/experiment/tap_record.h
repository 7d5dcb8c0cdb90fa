#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace edwards {

// Cumulative numbers of small and large grains whose centroid lies below each height
// (paper, section "Excitation protocols": the segregation check). Small = circumradius below
// the mean of the smallest and largest circumradius of the scene.
struct SegregationProfile {
  std::vector<double> heights;            // m, ascending
  std::vector<std::int32_t> small_below;  // per height
  std::vector<std::int32_t> large_below;
};

// What is measured at the end of one relaxation (one row of TAPS.csv, docs/running.md).
struct TapRecord {
  std::int32_t tap = 0;  // from 1
  double phi = 0.0;
  double phi_left = 0.0;
  double phi_right = 0.0;
  double kinetic_energy = 0.0;  // J, at the measurement
  bool at_rest = false;         // the rest criterion held at the measurement
  // Extensive stress S_ij = sum over grains in the test square of (s - x) (x) f, N m:
  // {sxx, sxy, syx, syy}, when measure.stress.
  std::optional<std::array<double, 4>> stress;
  std::optional<SegregationProfile> segregation;  // when measure.segregation
  double time = 0.0;                              // simulated time at the measurement, s
  std::uint64_t steps = 0;                        // integration steps since the start of the run
  double relaxation_time = 0.0;  // s from the end of the excitation to the measurement
};

// Receives taps as they are measured. Drivers (CSV file, SQLite run file, server store)
// implement it; the engine knows none of them.
class TapSink {
 public:
  virtual ~TapSink() = default;
  virtual void on_tap(const TapRecord& tap) = 0;
  // A checkpoint of the complete state after tap `tap` (serialised by experiment/checkpoint).
  virtual void on_checkpoint(std::int32_t tap, const std::string& blob) = 0;
};

}  // namespace edwards
