// Robot poses and measurements from Python, in the forms every binding accepts: a pose file
// (str or os.PathLike, read as the CLI reads --poses), a list of vendor pose strings, an
// (N, 4, 4) array of base_from_flange transforms (mm) or an (N, K) array of a vendor's numbers
// (pose_format); measurements as arrays (one row per pose) or as the CLI's CSV files.
#pragma once

#include <string>
#include <vector>

#include "binding_util.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/robot/serial_chain.h"

namespace tcpcal::python {

// True for a str or an os.PathLike (a file to read).
bool IsPath(const py::handle& obj);
std::string PathText(const py::handle& obj);

// nullptr for None; the IRB 2400 for "irb2400"; InputError otherwise.
const SerialChain* RobotByName(const py::object& name);

// The poses (see the file comment). ids: None (file ids, else "p01", "p02", ...) or one str per
// pose; kinds: None or one of "translation", "orientation" or None per pose.
std::vector<RobotPose> PosesFromPython(const py::handle& poses, const std::string& pose_format,
                                       const SerialChain* robot, const py::object& ids,
                                       const py::object& kinds);

// Observations (N, 4) px [u_left, v_left, u_right, v_right] or an observations.csv path, joined
// with the poses (by row, or by id for a file: poses without a row are named in `skipped`).
std::vector<PixelSample> PixelSamples(const std::vector<RobotPose>& poses,
                                      const py::handle& observations,
                                      std::vector<std::string>* skipped);
// Points (N, 3) mm in the sensor frame or a points.csv path, likewise.
std::vector<PointSample> PointSamples(const std::vector<RobotPose>& poses, const py::handle& points,
                                      std::vector<std::string>* skipped);

// InputError "NAME: must be a positive (non-negative) number, got X", the CLI's wording with the
// argument's name.
void CheckPositiveArg(const std::string& name, double value, bool allow_zero);

}  // namespace tcpcal::python
