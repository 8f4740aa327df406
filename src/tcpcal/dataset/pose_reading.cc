#include "tcpcal/dataset/pose_reading.h"

#include <Eigen/Geometry>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/geometry/euler.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// The Z-Y-X angles (deg) of a pose read by an Euler vendor's convention: (a, b, c) with
// R = Rz(a) Ry(b) Rx(c), whichever letters the vendor gives them.
Rigid3 WithEulerZyxDeg(const Rigid3& pose, const Eigen::Vector3d& abc_deg) {
  return Rigid3(QuaternionFromEulerZyxDeg(abc_deg), pose.translation);
}

PoseReading PositionsInMetres() {
  PoseReading r;
  r.description = "the positions read as metres";
  r.fix = "write the positions in millimetres (x 1000)";
  r.reread = [](const Rigid3& pose) { return Rigid3(pose.rotation, pose.translation * 1000.0); };
  return r;
}

std::vector<PoseReading> EulerReadings(const PoseFileFormat& declared) {
  const std::vector<std::string>& fields = VendorPoseFieldNames(declared.convention);
  const std::string first = fields[3], last = fields[5];
  const std::string vendor = PoseConventionDisplayName(declared.convention);
  std::vector<PoseReading> readings;
  PoseReading radians;
  radians.description = "the angles read as radians";
  radians.fix = "write the angles in degrees (x 57.2958), as " + vendor + " shows them";
  radians.reread = [](const Rigid3& pose) {
    return WithEulerZyxDeg(pose, EulerZyxDegFromQuaternion(pose.rotation) * kRadToDeg);
  };
  readings.push_back(radians);
  PoseReading exchanged;
  exchanged.description = first + " and " + last + " exchanged";
  exchanged.fix =
      "exchange the " + first + " and " + last + " values (" + vendor + ": docs/vendor-poses.md)";
  exchanged.reread = [](const Rigid3& pose) {
    const Eigen::Vector3d abc = EulerZyxDegFromQuaternion(pose.rotation);
    return WithEulerZyxDeg(pose, Eigen::Vector3d(abc.z(), abc.y(), abc.x()));
  };
  readings.push_back(exchanged);
  PoseReading reversed;
  reversed.description = "the angles composed in the opposite order (R = Rx Ry Rz)";
  reversed.fix = "convert the angles to " + vendor +
                 "'s R = Rz Ry Rx (docs/vendor-poses.md) before writing them";
  reversed.reread = [](const Rigid3& pose) {
    const Eigen::Vector3d abc = EulerZyxDegFromQuaternion(pose.rotation) * kDegToRad;
    const Eigen::Quaterniond q = Eigen::AngleAxisd(abc.z(), Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(abc.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(abc.x(), Eigen::Vector3d::UnitZ());
    return Rigid3(q.normalized(), pose.translation);
  };
  readings.push_back(reversed);
  readings.push_back(PositionsInMetres());
  return readings;
}

}  // namespace

Rigid3 QuaternionReadAsXyzw(const Rigid3& read_as_wxyz) {
  const Eigen::Quaterniond& q = read_as_wxyz.rotation;  // (w, x, y, z) = (q1, q2, q3, q4)
  return Rigid3(Eigen::Quaterniond(q.z(), q.w(), q.x(), q.y()), read_as_wxyz.translation);
}

Rigid3 QuaternionReadAsWxyz(const Rigid3& read_as_xyzw) {
  const Eigen::Quaterniond& q = read_as_xyzw.rotation;  // (x, y, z, w) = (q1, q2, q3, q4)
  return Rigid3(Eigen::Quaterniond(q.x(), q.y(), q.z(), q.w()), read_as_xyzw.translation);
}

std::vector<PoseReading> PlausiblePoseReadings(const PoseFileFormat& declared) {
  using Layout = PoseFileFormat::Layout;
  std::vector<PoseReading> readings;
  if (declared.layout == Layout::kJoints) return readings;
  switch (declared.convention) {
    case PoseConvention::kAbb: {
      PoseReading order;
      if (declared.quaternion_xyzw) {
        order.description = "the quaternion read as w, x, y, z";
        order.format = PoseFileFormat{Layout::kCsv, PoseConvention::kAbb, false};
        order.reread = QuaternionReadAsWxyz;
      } else {
        order.description = "the quaternion read as x, y, z, w";
        if (declared.layout == Layout::kCsv) {
          order.format = PoseFileFormat{Layout::kCsv, PoseConvention::kAbb, true};
        } else {
          order.fix = "write RAPID quaternions as [q1,q2,q3,q4] = w, x, y, z";
        }
        order.reread = QuaternionReadAsXyzw;
      }
      readings.push_back(order);
      readings.push_back(PositionsInMetres());
      break;
    }
    case PoseConvention::kKuka:
    case PoseConvention::kFanuc:
    case PoseConvention::kYaskawa:
      readings = EulerReadings(declared);
      break;
    case PoseConvention::kUr: {
      PoseReading degrees;
      degrees.description = "the rotation vector read as degrees";
      degrees.fix = "write the rotation vector in radians (x 0.0174533), as URScript takes it";
      degrees.reread = [](const Rigid3& pose) {
        return Rigid3::FromRotationVector(pose.RotationVector() * kDegToRad, pose.translation);
      };
      readings.push_back(degrees);
      break;
    }
  }
  return readings;
}

}  // namespace tcpcal
