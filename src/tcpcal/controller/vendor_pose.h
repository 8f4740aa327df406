// Robot vendors' pose conventions: the numbers a controller shows for a rigid transform, and the
// text a user pastes from (or into) a robot program. Everything here converts at the edge between
// tcpcal's Rigid3 (mm, unit quaternion) and a vendor's units and order; docs/vendor-poses.md has
// the tables and examples, docs/conventions.md the frames.
//
//   convention  numbers, in order                      units        rotation
//   kAbb        x y z q1 q2 q3 q4                      mm           quaternion, q1 = w
//   kKuka       X Y Z A B C                            mm, deg      R = Rz(A) Ry(B) Rx(C)
//   kFanuc      X Y Z W P R                            mm, deg      R = Rz(R) Ry(P) Rx(W)
//   kYaskawa    X Y Z Rx Ry Rz                         mm, deg      R = Rz(Rz) Ry(Ry) Rx(Rx)
//   kUr         x y z rx ry rz                         METRES, rad  rotation vector (axis*angle)
//
// The Euler conventions are geometry/euler.h's Z-Y-X angles (gimbal lock: C = W = Rx = 0).
//
// Text, as written by FormatVendorPose (six decimals) and read by ParseVendorPose:
//   kAbb      [[x,y,z],[q1,q2,q3,q4]]                  (RAPID pose / robtarget trans+rot)
//   kKuka     {X 1.0,Y 2.0,Z 3.0,A 4.0,B 5.0,C 6.0}    (KRL FRAME/POS/E6POS aggregate)
//   kFanuc    X 1.0 Y 2.0 Z 3.0 W 4.0 P 5.0 R 6.0
//   kYaskawa  X 1.0 Y 2.0 Z 3.0 Rx 4.0 Ry 5.0 Rz 6.0
//   kUr       p[x,y,z,rx,ry,rz]                        (URScript pose)
// Parsing accepts more than this (declarations, robtarget/tooldata literals, E6POS lines, Fanuc
// .LS "X = 1.0 mm," lines, set_tcp(...)): see ParseVendorPose.
//
// The transform converted is whatever the user's numbers mean: base_from_flange for a robot
// position, flange_from_tool for a tool definition. These functions do not rename frames.
#pragma once

#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

enum class PoseConvention { kAbb, kKuka, kFanuc, kYaskawa, kUr };

// "abb", "kuka", "fanuc", "yaskawa", "ur": the names ParsePoseConvention accepts.
const char* PoseConventionName(PoseConvention convention);
// The vendor as people write it in prose: "ABB", "KUKA", "Fanuc", "Yaskawa", "UR".
const char* PoseConventionDisplayName(PoseConvention convention);
// Case-insensitive. Throws InputError "<context>: unknown pose convention 'x' (expected ...)".
PoseConvention ParsePoseConvention(std::string_view name, const std::string& context = "");

// The names of the numbers, in order (the table above): "x","y","z","q1".."q4" for ABB,
// "X","Y","Z","A","B","C" for KUKA, ... "rx","ry","rz" for UR. Seven for ABB, six otherwise.
const std::vector<std::string>& VendorPoseFieldNames(PoseConvention convention);

// Tolerances of the input validation, which reject the classic slips rather than rounding.
// An ABB quaternion must have norm 1 within this (six printed decimals give ~1e-6; a typo or a
// missing component gives far more); it is then normalised.
inline constexpr double kAbbQuaternionNormTolerance = 1e-3;
// A UR translation component beyond this many metres is taken for millimetres: no UR arm
// reaches past 1.8 m, so 5 m leaves room for a large user frame but not for a unit slip.
inline constexpr double kUrMaxPlausibleMetres = 5.0;
// A UR rotation vector longer than this (rad) is taken for degrees: the controller always
// reports |rvec| <= pi; 2 pi still admits a hand-written non-canonical one.
inline constexpr double kUrMaxPlausibleRotationVector = 2.0 * std::numbers::pi;
// Within this of theta = pi the UR rotation vector's sign is made canonical (FormatVendorPose,
// ToVendorPoseNumbers): of v and -v, the one whose first component with |v_i| > this is
// positive. The two differ by a rotation of 2 |pi - theta| <= 2e-9 rad.
inline constexpr double kUrHalfTurnTolerance = 1e-9;

// The vendor's numbers for a transform (translation in mm inside tcpcal), in the order and units
// of the table above. Canonical forms, so that equal transforms give equal numbers:
//   ABB     w >= 0; when |w| <= 1e-9, the first of x, y, z with magnitude > 1e-9 is positive
//           (either sign is the same rotation, so this changes nothing).
//   Euler   a in (-180, 180], b in [-90, 90], c in (-180, 180] (geometry/euler.h).
//   UR      |rvec| in [0, pi], with the sign rule of kUrHalfTurnTolerance at theta ~ pi.
std::vector<double> ToVendorPoseNumbers(const Rigid3& target_from_source,
                                        PoseConvention convention);

// The inverse. `numbers` must have VendorPoseFieldNames(convention).size() entries. Throws
// InputError, prefixed with `context` (e.g. "poses.txt:7"), naming the field for: a wrong count,
// a non-finite number, an ABB quaternion whose norm is off by more than
// kAbbQuaternionNormTolerance, a UR translation beyond kUrMaxPlausibleMetres ("UR poses are in
// metres"), a UR rotation vector beyond kUrMaxPlausibleRotationVector, a position beyond
// kMaxInputPosition_mm or an Euler angle beyond kMaxInputAngle_deg (util/input_limits.h).
Rigid3 FromVendorPoseNumbers(PoseConvention convention, const std::vector<double>& numbers,
                             const std::string& context = "");

// The vendor's own text for a transform, six decimals, from ToVendorPoseNumbers's numbers.
// "-0.000000" is never printed, nor is an Euler angle "-180.000000" (it prints as 180.000000),
// so that a half turn prints the same whichever side of it rounding fell.
std::string FormatVendorPose(const Rigid3& target_from_source, PoseConvention convention);

// Parses one pose in the vendor's syntax; spaces and newlines between tokens are free, numbers
// may have a sign and an exponent. Accepted beyond FormatVendorPose's output:
//   kAbb      a RAPID pose [[x,y,z],[q1..q4]], robtarget [[x,y,z],[q1..q4],[cf1,cf4,cf6,cfx],
//             [e1..e6]] (robconf and extax ignored), or tooldata [robhold,[[x,y,z],[q1..q4]],
//             [tload]] (its tframe), each optionally as a declaration such as
//             "CONST robtarget p1:=[...];" or "PERS tooldata tool1:=[...];" (storage classes
//             CONST/PERS/VAR, optionally LOCAL/TASK; a trailing "!" comment is ignored).
//   kKuka     an aggregate {X ..,Y ..,Z ..,A ..,B ..,C ..}: keys in any order, case-insensitive,
//             the space after a key optional; other keys (S, T, E1..E6) are ignored; an optional
//             type prefix "{E6POS: ...}"; optionally as "DECL E6POS XP1={...}", "TOOL_DATA[1]=
//             {...}" or "$TOOL={...}"; a trailing ";" comment is ignored.
//   kFanuc    KEY [=] VALUE [unit] for X, Y, Z, W, P, R, each exactly once, any order,
//             separated by spaces and/or commas; units, when given, must be mm and deg (so a
//             .LS position's "X = 100.000 mm, ..., R = 0.000 deg" lines parse).
//   kYaskawa  the same with keys X, Y, Z, Rx, Ry, Rz.
//   kUr       p[x,y,z,rx,ry,rz], optionally as "name = p[...]" or "set_tcp(p[...])"; a trailing
//             "#" comment is ignored.
// Then validated as FromVendorPoseNumbers. Throws InputError "<context>: <Vendor> pose: ..."
// naming what is wrong: the field or key, the offending text, and what was expected.
Rigid3 ParseVendorPose(PoseConvention convention, std::string_view text,
                       const std::string& context = "");

}  // namespace tcpcal
