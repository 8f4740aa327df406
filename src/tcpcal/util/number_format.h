// Numbers as text, the one way every file, message, report and robot program of tcpcal writes a
// fixed-point number.
#pragma once

#include <string>

namespace tcpcal {

// printf("%.*f"): `decimals` fixed decimals (0..17, CHECKed); a value that rounds to zero prints
// without a sign ("0.000", never "-0.000", which some controllers reject and every reader
// misreads as meaningful); non-finite values print as "n/a".
std::string FormatFixed(double value, int decimals);

// Exactly printf("%.*f") (0..17 decimals, CHECKed), a negative zero keeping its sign
// ("-0.000000") and non-finite values printed as printf prints them: the text a controller's
// own number formatting produces, for the robot-link lines a robot program and tcpcal must write
// byte for byte alike (docs/robot-link.md).
std::string FormatFixedAsPrintf(double value, int decimals);

// A number for a message: `significant` significant digits (1..17, CHECKed) in the shortest of
// fixed or scientific notation, as `std::ostream << std::setprecision(significant)` writes it
// ("0.0123", "1.23e+04", "inf").
std::string FormatSignificant(double value, int significant = 3);

}  // namespace tcpcal
