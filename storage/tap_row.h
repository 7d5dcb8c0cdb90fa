#pragma once

#include "engine/experiment/tap_record.h"
#include "storage/sqlite.h"

namespace edwards {

// The taps tables of run files and of the server's store, defined once. Both hold these
// columns after their key (a run file's `tap`, the store's `job_id, tap`); stress is all or
// nothing (NULL when not measured), a value that does not exist (NaN) is NULL.

// "tap, phi, ..., relaxation_time": the 14 columns in the order of the codec below.
inline constexpr const char* kTapColumns =
    "tap, phi, phi_left, phi_right, kinetic_energy, at_rest, sxx, sxy, syx, syy, segregation, "
    "time, steps, relaxation_time";
inline constexpr int kTapColumnCount = 14;

// The column definitions after `tap`, for CREATE TABLE taps (... tap INTEGER ..., <these>).
inline constexpr const char* kTapValueColumnsSql = R"sql(
  phi REAL,
  phi_left REAL,
  phi_right REAL,
  kinetic_energy REAL,
  at_rest INTEGER NOT NULL CHECK (at_rest IN (0, 1)),
  sxx REAL,                        -- stress: NULL when not measured
  sxy REAL,
  syx REAL,
  syy REAL,
  segregation TEXT,                -- {"heights", "small_below", "large_below"} or NULL
  time REAL NOT NULL,
  steps INTEGER NOT NULL,
  relaxation_time REAL NOT NULL)sql";

// "?first, ?first+1, ..., ?first+13": the placeholders of the kTapColumns, numbered from `first`.
std::string tap_placeholders(int first);

// Binds the kTapColumns of `tap` to parameters first .. first + 13.
void bind_tap(sqlite::Statement& s, int first, const TapRecord& tap);

// A tap from a row whose columns 0..13 are the kTapColumns. Throws nlohmann::json::exception
// for an unreadable segregation.
TapRecord tap_from_row(const sqlite::Statement& s);

}  // namespace edwards
