// The measurement files of a TCP calibration (docs/formats.md):
//   observations.csv  id,u_left,v_left,u_right,v_right   the target centre in both images, px
//                     (OpenCV convention: integer coordinates are pixel centres)
//   points.csv        id,x_mm,y_mm,z_mm                   the target centre in the sensor frame
// and the join of either with the poses by id, which the solvers consume.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/dataset/pose_file.h"

namespace tcpcal {

struct StereoObservation {
  std::string id;
  Eigen::Vector2d uv_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv_right = Eigen::Vector2d::Zero();
  int line = 0;
};

struct PointObservation {
  std::string id;
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();  // mm
  int line = 0;
};

// Throw InputError naming file, line and field for a missing/unknown column, a bad number, an
// empty or duplicate id, or a file without rows.
std::vector<StereoObservation> ParseObservationsCsv(std::string_view contents,
                                                    const std::string& file);
std::vector<StereoObservation> ReadObservationsCsv(const std::filesystem::path& path);
std::vector<PointObservation> ParsePointsCsv(std::string_view contents, const std::string& file);
std::vector<PointObservation> ReadPointsCsv(const std::filesystem::path& path);

// Rows matched by id, in the poses' order. A measurement whose id has no pose is an InputError
// (naming the measurement file and line); a pose without a measurement (the target was not
// found there) is skipped and named in `skipped` when given.
std::vector<PixelSample> JoinByPoseId(const std::vector<RobotPose>& poses,
                                      const std::vector<StereoObservation>& observations,
                                      const std::string& observations_file,
                                      std::vector<std::string>* skipped = nullptr);
std::vector<PointSample> JoinByPoseId(const std::vector<RobotPose>& poses,
                                      const std::vector<PointObservation>& points,
                                      const std::string& points_file,
                                      std::vector<std::string>* skipped = nullptr);

}  // namespace tcpcal
