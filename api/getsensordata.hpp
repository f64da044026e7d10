#pragma once
// GetSensorData logfiles (the IPIN competitions' Android app; formats.md §2): one `;`-separated
// record a line, `%` header lines. AppTimestamp (field 1) is the common clock of all records.
#include <string_view>

#include "api/parse_error.hpp"
#include "api/parsed_session.hpp"

namespace traverse::api {

// ACCE/GYRO/MAGN → accelerometer/gyroscope/magnetometer, PRES → barometer, GNSS → gnss (the app
// logs each fix twice: identical consecutive fixes are kept once), POSI → control points
// ("POSI <counter>", σ 0.5 m). t0 from the first fix's UTC field, else the header's creation
// date. Records the engine does not use are counted in the notes. A bad number in a used field
// throws ParseError with line, record type, field index and name.
ParsedSession parse_getsensordata(std::string_view text);

}  // namespace traverse::api
