#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/experiment/tap_record.h"

namespace edwards {

// Which optional columns a tap table has.
struct TapTableColumns {
  bool stress = false;
  bool segregation = false;
};

// The taps.csv of a job folder (`edwards export`): the columns of TAPS.csv, written by
// TapCsvWriter::row so they are the same bytes, then every other field the stores keep, so that
// a job's taps round-trip exactly:
//   tap,phi,phi_left,phi_right,kinetic_energy,at_rest[,sxx,sxy,syx,syy],time,steps,
//   relaxation_time[,segregation]
// Numbers in their shortest exact form; an empty field is a value that does not exist (NaN,
// stress or segregation not measured for that tap). `segregation` is the stores' JSON
// (storage/segregation_json) as one quoted CSV field (RFC 4180: quotes doubled).
std::string tap_table_header(TapTableColumns columns);
std::string tap_table_row(const TapRecord& tap, TapTableColumns columns);  // with its newline
// The header line and one row per tap.
std::string tap_table(const std::vector<TapRecord>& taps, TapTableColumns columns);

struct TapTable {
  TapTableColumns columns;
  std::vector<TapRecord> taps;
};

// A tap table that names where it is wrong: "line 7, column phi: ...".
class TapTableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads what tap_table wrote: one of its headers, then rows of taps 1, 2, 3... each ending in a
// newline (a file cut short is refused, not read in part). Throws TapTableError.
TapTable parse_tap_table(std::string_view text);

}  // namespace edwards
