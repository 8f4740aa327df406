// Where the centre of a circular target really is in the image, and the target's 3-D pose,
// from the conic its outline projects to. This removes the perspective bias of circular targets:
// the centre of the image ellipse of a tilted circle is not the image of the circle's centre
// (Ahn, Warnecke & Kotowski, Photogramm. Rec. 16(93) 1999; Heikkila, PAMI 22(10) 2000). The
// shift is about f (r/d)^2 sin(w) cos(w) for a circle of radius r at distance d tilted by w:
// 0.34 px at f = 2370 px, r = 3 mm, d = 165 mm, w = 30 deg.
//
// All conics here are in NORMALISED camera coordinates x = (X/Z, Y/Z, 1) of an ideal pinhole
// camera (distortion already removed): a conic fitted in undistorted pixels u = K x becomes
// Q = K^T C K (NormalizedConic). 3-D quantities are in the camera frame, in mm.
//
// Disk. The conic Q is also the cone P^T Q P = 0 through the camera centre and the circle.
// With Q's eigenvalues l1 >= l2 > 0 > l3 (after a sign flip) and eigenvectors e1, e2, e3,
// Q - l2 I = (a X + b Z)(a X - b Z) in the eigenbasis, a = sqrt(l1 - l2), b = sqrt(l2 - l3), so
// every plane with normal a e1 +- b e3 cuts the cone in a circle: two supporting planes, two
// poses (Shiu & Ahmad, IEEE T-RA 5(4) 1989; Safaee-Rad et al., IEEE T-RA 8(5) 1992; Chen, Wu &
// Wada, ECCV 2004, "Camera calibration with two arbitrary coplanar circles", sec. 2). The image
// of the circle's centre is the pole of the plane's vanishing line l = n w.r.t. the conic,
// x_c ~ Q^-1 n (Kanatani, "Geometric computation for machine vision", 1993): it needs the
// normal, not the radius. The radius fixes the distance, so the 3-D centre needs it.
//
// Sphere. A sphere's silhouette is the intersection of the image plane with a right circular
// cone with apex at the camera centre, axis s through the sphere centre and half-angle
// alpha = asin(R / |S|): Q ~ s s^T - cos^2(alpha) I. Its odd eigenvector (eigenvalue sin^2
// alpha, the other two being -cos^2 alpha) is s, so the image of the sphere's centre is
// s / s_z — on the ellipse's major axis, nearer to the principal point than the ellipse centre
// (tan is convex: (tan(t + alpha) + tan(t - alpha)) / 2 > tan t) — with no diameter needed;
// tan^2(alpha) = -l_odd / l_pair gives the distance when R is known.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "tcpcal/camera/camera.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// Q = K^T C K: a conic in (undistorted) pixels to normalised coordinates, and back.
Eigen::Matrix3d NormalizedConic(const Eigen::Matrix3d& conic_px, const Camera& camera);
Eigen::Matrix3d PixelConic(const Eigen::Matrix3d& conic_xn, const Camera& camera);

// The image conic (normalised coordinates) of a circle with centre, unit normal and radius in
// the camera frame. kDegenerate when the circle's plane passes through the camera centre.
StatusOr<Eigen::Matrix3d> ProjectCircle(const Eigen::Vector3d& center_in_cam,
                                        const Eigen::Vector3d& normal_in_cam, double radius_mm);

// The image conic (normalised coordinates) of a sphere's outline. kOutOfRange when the camera
// centre is inside the sphere.
StatusOr<Eigen::Matrix3d> ProjectSphere(const Eigen::Vector3d& center_in_cam, double radius_mm);

// One of the two circle poses consistent with a conic.
struct DiskPoseCandidate {
  Eigen::Vector3d normal_in_cam;      // unit normal of the supporting plane, towards the camera
  Eigen::Vector2d center_xn;          // image of the circle's true centre, normalised coordinates
  Eigen::Vector3d center_dir_in_cam;  // unit ray towards the centre (center_xn, 1) normalised
  // The 3-D centre (mm); only when a radius was given.
  std::optional<Eigen::Vector3d> center_in_cam;
};

// Both circle poses for a conic (normalised coordinates) and the circle radius (mm; 0 = not
// known: no center_in_cam). kDegenerate unless Q has the signature of a real cone (two
// eigenvalues of one sign, one of the other). When the two eigenvalues of one sign coincide
// (a circle seen head-on along its axis) the candidates coincide.
StatusOr<std::array<DiskPoseCandidate, 2>> DiskPosesFromConic(const Eigen::Matrix3d& conic_xn,
                                                              double radius_mm = 0.0);

// Index of the candidate whose normal is nearer to `approx_normal_in_cam` (sign ignored), e.g.
// the tool's z axis from the robot's reported pose and a rough sensor_from_base.
int ChooseDiskPoseByNormal(const std::array<DiskPoseCandidate, 2>& candidates,
                           const Eigen::Vector3d& approx_normal_in_cam);

struct StereoDiskChoice {
  int left = 0;                      // index into the left camera's candidates
  int right = 0;                     // index into the right camera's candidates
  double angle_rad = 0.0;            // angle between the chosen normals, both in the left frame
  double runner_up_angle_rad = 0.0;  // the next-best pair's: a margin for deciding ambiguity
};

// Resolves the two-fold ambiguity in both cameras at once: the true plane has the same normal
// seen from both cameras, the mirror solutions in general do not.
StereoDiskChoice ChooseDiskPosesByStereo(const std::array<DiskPoseCandidate, 2>& left,
                                         const std::array<DiskPoseCandidate, 2>& right,
                                         const Rigid3& right_from_left);

struct SphereCentre {
  Eigen::Vector2d center_xn;          // image of the sphere centre, normalised coordinates
  Eigen::Vector3d center_dir_in_cam;  // unit ray towards the centre
  double half_angle_rad = 0.0;        // of the silhouette cone
  // |l_pair1 - l_pair2| / |l_pair|: 0 for an exact sphere outline; a few 1e-3 from fit noise.
  double pair_eigenvalue_mismatch = 0.0;
  std::optional<Eigen::Vector3d> center_in_cam;  // mm, only when a radius was given
};

// The sphere centre from its outline's conic (normalised coordinates) and, optionally, its
// radius (mm; 0 = not known). kDegenerate unless Q has a cone's signature.
StatusOr<SphereCentre> SphereCentreFromConic(const Eigen::Matrix3d& conic_xn,
                                             double radius_mm = 0.0);

// A unit normal tilted by `tilt_rad` away from the line of sight to `center_in_cam` (towards the
// camera at tilt 0), about the horizontal axis center x (0, 1, 0): the geometry the CLI uses to
// predict the bias for a given tilt.
Eigen::Vector3d TiltedNormal(const Eigen::Vector3d& center_in_cam, double tilt_rad);

// The perspective bias of a disk in pixels: (centre of the image ellipse, i.e. what an
// unbiased ellipse fitter in undistorted coordinates reports, mapped into the image) minus
// (projection of the true centre). kDegenerate/kOutOfRange when the disk cannot be imaged.
StatusOr<Eigen::Vector2d> DiskBiasPx(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                                     const Eigen::Vector3d& normal_in_cam, double radius_mm);
// The same for a sphere.
StatusOr<Eigen::Vector2d> SphereBiasPx(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                                       double radius_mm);

// Pixel (distorted, in the image) of normalised undistorted coordinates.
Eigen::Vector2d PixelFromNormalized(const Camera& camera, const Eigen::Vector2d& xn);

}  // namespace tcpcal
