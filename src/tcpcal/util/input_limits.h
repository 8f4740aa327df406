// The ranges a number read from a file, a flag or a socket line must lie in, checked where it is
// parsed so that an absurd value is refused with the file, line and field that hold it instead
// of reaching the solvers (where 1e308 overflows to inf and trips a CHECK meant for bugs).
// Each limit is far beyond any real value and far inside what the arithmetic downstream
// survives; the message says the limit and why (docs/formats.md, "Numbers").
#pragma once

#include <string>

namespace tcpcal {

// A position, translation or length in mm: 100 m is larger than any robot cell, and squared
// (least-squares normal equations, covariances) it stays far from double overflow while keeping
// sub-micrometre resolution.
inline constexpr double kMaxInputPosition_mm = 1e5;
// A target (disk, sphere) diameter in mm: markers are millimetres to centimetres across.
inline constexpr double kMaxInputTargetDiameter_mm = 1000.0;
// ... and at least this: a 0.1 mm marker is below a pixel at any working distance of a cell.
inline constexpr double kMinInputTargetDiameter_mm = 0.1;
// An Euler or joint angle in degrees: controllers report (-180, 180] or joint ranges within a
// few turns; ten turns leaves room for hand-written angles and keeps sin/cos exact to 1e-12.
inline constexpr double kMaxInputAngle_deg = 3600.0;
// A pixel coordinate (u, v) or principal point: beyond any sensor (kMaxInputImageSide_px) with
// room for points projected outside the image.
inline constexpr double kMaxInputPixel_px = 1e6;
// An image side: the widest industrial sensors are ~14000 px; one 16384^2 8-bit image is 256 MiB,
// so a larger size in a rig file is a typo, not a camera.
inline constexpr int kMaxInputImageSide_px = 16384;
// A focal length in pixels: a 16384 px sensor behind a 1 degree field of view is ~1e6 px.
inline constexpr double kMaxInputFocal_px = 1e7;
// A lens distortion coefficient: real k1..k3, p1, p2 are within +-100 (fisheyes fit with the
// pinhole model reach tens); beyond it the polynomial overflows for points at the image corner.
inline constexpr double kMaxInputDistortion = 1e4;

// InputError "WHERE: field FIELD: VALUE is beyond +-LIMIT UNIT: WHY" unless |value| <= limit
// (a NaN fails too). `where` is the InputLocation of the number ("poses.csv:7"); `why` says
// what the limit stands for.
void RequireMagnitudeAtMost(double value, double limit, const std::string& unit,
                            const std::string& where, const std::string& field,
                            const std::string& why);
// The same for a position in mm against kMaxInputPosition_mm.
void RequirePosition_mm(double value_mm, const std::string& where, const std::string& field);
// The same for an angle in degrees against kMaxInputAngle_deg.
void RequireAngle_deg(double value_deg, const std::string& where, const std::string& field);

}  // namespace tcpcal
