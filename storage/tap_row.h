#pragma once

#include "engine/experiment/tap_record.h"
#include "storage/sqlite.h"

namespace edwards {

// A tap from a row whose columns 0..13 are tap, phi, phi_left, phi_right, kinetic_energy,
// at_rest, sxx, sxy, syx, syy, segregation, time, steps, relaxation_time: the layout of the
// taps tables of run files and of the server's store. Stress is all or nothing (NULL when not
// measured). Throws nlohmann::json::exception for an unreadable segregation.
TapRecord tap_from_row(const sqlite::Statement& s);

}  // namespace edwards
