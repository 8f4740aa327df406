// A calibrated stereo pair: left camera (= the sensor frame), right camera and
// right_from_left, OpenCV's x_right = R * x_left + T with T in mm.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct StereoRig {
  std::string name;  // preset name or file it was read from
  Camera left;
  Camera right;
  Rigid3 right_from_left;
  // What the loader had to do to the data, for the user to see (e.g. "R was orthonormal only
  // to 2.3e-06; fitted onto SO(3)").
  std::vector<std::string> notes;
};

// Built-in rigs. "paper-2015" is the stereo sensor of Liu et al. 2015, section 3.1 (two
// BFLY-PGE-13E4M, 1280x1024): the paper's a_x, a_y, u0, v0, k1, k2, p1, p2 exactly, k3 = 0 (not
// given), R and T (mm) as printed. The printed R is orthonormal only to 4e-7, so the preset
// fits it onto SO(3) (FitToRotation) and its notes give the measured error.
// kNotFound for an unknown name; the message lists the known ones.
StatusOr<StereoRig> StereoRigPreset(const std::string& name);
std::vector<std::string> StereoRigPresetNames();

// Reads OpenCV FileStorage YAML (or XML/JSON, by extension) with the keys of OpenCV's stereo
// sample (samples/cpp/stereo_calib.cpp): M1, D1 (left), M2, D2 (right), R, T (right_from_left:
// x_right = R * x_left + T, T in mm), plus the image size as `image_width` + `image_height`
// (what SaveStereoRig writes) or `imageSize` / `image_size` = [width, height]. Without an image
// size, width and height stay 0 and a note says the size will come from the images.
// D may have 4, 5, 8, 12 or 14 entries (OpenCV's models); only k1, k2, p1, p2, k3 are modelled,
// so non-zero higher terms are rejected. R must be orthonormal within kRotationFileTolerance;
// it is then fitted onto SO(3) and a note gives the measured error.
// Throws InputError naming the file and key on a missing file, malformed YAML, a missing key,
// a wrong matrix size, an unsupported distortion model, skew, or an R that is no rotation.
StereoRig LoadStereoRig(const std::filesystem::path& path);
// The two-file form of the stereo sample: intrinsics (M1 D1 M2 D2, image size optional) and
// extrinsics (R T; its rectification keys R1 R2 P1 P2 Q are ignored).
StereoRig LoadStereoRig(const std::filesystem::path& intrinsics_path,
                        const std::filesystem::path& extrinsics_path);

// Writes the one-file form read by LoadStereoRig (keys image_width, image_height when known, M1,
// D1 as 1x5, M2, D2, R, T as 3x1) atomically: the file is complete or untouched. Throws
// InputError naming the path when it cannot be written.
void SaveStereoRig(const StereoRig& rig, const std::filesystem::path& path);

}  // namespace tcpcal
