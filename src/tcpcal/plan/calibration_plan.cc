#include "tcpcal/plan/calibration_plan.h"

#include <cctype>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/util/check.h"

namespace tcpcal {

void CalibrationPlanOptions::Check() const {
  trajectory.Check();
  marker.Check();
  TCPCAL_CHECK_MSG(trajectory.num_orientations == 0 || trajectory.num_orientations >= 3,
                   "num_orientations=" << trajectory.num_orientations
                                       << ": 1 or 2 tilts turn about a single line");
  TCPCAL_CHECK(up_in_base.allFinite() && up_in_base.norm() > 0.0);
  if (verification) {
    verification->Check();
    TCPCAL_CHECK(std::isalpha(static_cast<unsigned char>(verification_id_prefix)) != 0);
  }
}

StatusOr<CalibrationPlan> PlanCalibration(const StereoRig& rig,
                                          const Rigid3& start_base_from_flange,
                                          const CalibrationPlanOptions& options) {
  options.Check();
  if (!rig.left.HasImageSize() || !rig.right.HasImageSize()) {
    return InvalidArgument("rig '" + rig.name +
                           "' has no image size (image_width, image_height): the visibility "
                           "checks need it");
  }
  const StereoGeometry geometry = DescribeStereoRig(rig);
  if (!geometry.closest_approach) {
    return Degenerate("rig '" + rig.name +
                      "': the optical axes have no closest approach in front of both cameras, "
                      "so there is no image centre to start the target at");
  }
  const Eigen::Vector3d z_right_in_sensor =
      rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d toward_cameras =
      -(Eigen::Vector3d::UnitZ() + z_right_in_sensor).normalized();
  const Rigid3& nominal_tool = options.trajectory.nominal_flange_from_tool;
  StatusOr<Rigid3> sensor_from_base = SensorFromBaseFacing(
      start_base_from_flange * nominal_tool, geometry.closest_approach->midpoint_in_sensor,
      toward_cameras, options.up_in_base);
  if (!sensor_from_base.ok()) return sensor_from_base.status();

  // CheckTargetVisible looks at the rig, the tool, the sensor and the markers of a Cell; the
  // planning cell puts the nominal tool where the simulator puts the true one.
  Cell cell{.rig = rig,
            .nominal_robot =
                options.robot != nullptr ? *options.robot : SerialChain(SerialChainParameters{}),
            .start_q_controller = Joints::Zero(),
            .start_q_serial = Joints::Zero(),
            .start_base_from_flange = start_base_from_flange,
            .gt_flange_from_tool = nominal_tool,
            .gt_sensor_from_base = *sensor_from_base,
            .markers = {options.marker}};

  CalibrationPlan plan;
  plan.start_base_from_flange = start_base_from_flange;
  plan.assumed_sensor_from_base = *sensor_from_base;
  plan.tcp_in_sensor_at_start = cell.TcpInSensor(start_base_from_flange);
  if (Status visible =
          CheckTargetVisible(cell, "start", start_base_from_flange, options.trajectory);
      !visible.ok()) {
    return visible;
  }

  std::vector<TrajectoryPose> planned =
      options.verification
          ? MakeVerificationPoses(start_base_from_flange, nominal_tool, *options.verification,
                                  options.verification_id_prefix)
          : MakeTrajectoryPoses(start_base_from_flange, options.trajectory);
  if (options.robot != nullptr) {
    // The start pose's joints from IK with restarts: the arm configuration found here is the
    // one every planned pose keeps (PlanTrajectory seeds each pose's IK at it).
    StatusOr<Joints> start_q =
        SolveIk(*options.robot, start_base_from_flange, Joints::Zero(), IkOptions{});
    if (!start_q.ok()) {
      return Status(start_q.status().code(), "start pose: " + start_q.status().message());
    }
    plan.start_q_serial = *start_q;
    cell.start_q_serial = *start_q;
    cell.start_q_controller = options.robot->ControllerFromSerialJoints(*start_q);
    StatusOr<std::vector<TrajectoryPose>> poses =
        PlanPoses(cell, std::move(planned), options.trajectory);
    if (!poses.ok()) return poses.status();
    plan.poses = std::move(poses).value();
  } else {
    plan.poses = std::move(planned);
    for (const TrajectoryPose& pose : plan.poses) {
      if (Status visible =
              CheckTargetVisible(cell, pose.id, pose.base_from_flange, options.trajectory);
          !visible.ok()) {
        return visible;
      }
    }
  }
  for (const TrajectoryPose& pose : plan.poses) {
    const Eigen::Vector3d tcp_in_left = cell.TcpInSensor(pose.base_from_flange);
    // CheckTargetVisible passed, so the TCP is in front of both cameras.
    plan.uv_left.push_back(*rig.left.Project(tcp_in_left));
    plan.uv_right.push_back(*rig.right.Project(rig.right_from_left * tcp_in_left));
  }
  return plan;
}

}  // namespace tcpcal
