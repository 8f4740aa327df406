// The consensus of the targets' sightings across poses, on a tool that carries several targets
// (tool_frame.h). With sensor_from_base known (from a first solve on the most seen target, or a
// stored cell), every pose alone puts a target in the flange,
//   q_i = flange_from_base_i * base_from_sensor * p_in_sensor_i,
// and the true target lands on one place. What else can be picked in its place (each image and
// stereo check passed, at the right distances from the other targets of that one pose) is of
// two kinds: a look-alike on the tool itself (a bolt head or round part of the target's size),
// which lands on a place of its own, pose after pose; and a blob of the scene, which lands
// somewhere else each time. So each target's sightings are grouped into places (within a gate
// of one another), the places seen at least twice are the tool's features, and the tool's
// declared geometry chooses among them: the place of each target must lie at the declared
// distances from the places of the others. Not the number of sightings: a look-alike on the
// tool may be seen more often than the target. A target with two places that fit, or none, is
// not placed, and none of its sightings is trusted (docs/vision.md, "Several targets").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct SightingConsensusOptions {
  // Sightings within this distance (mm) of a place belong to it. A robot's kinematic error
  // moves a target 20 mm from the TCP by well under 1 mm in the flange (the first solve's cell
  // absorbs most of it at the most seen target); look-alikes are millimetres to tens of
  // millimetres away. 2 mm is robust_start.h's floor too.
  double gate_mm = 2.0;
  // Two places fit the declared geometry when their distance differs from the declared one by
  // at most this (mm) plus max_distance_fraction of it (a tool measured with a caliper).
  double max_distance_mismatch_mm = 2.0;
  double max_distance_fraction = 0.03;
  void Check() const;
};

// One target's sightings (one PointSample per pose that saw it) and where the tool declares it.
struct TargetSightings {
  std::string id;
  Eigen::Vector3d p_in_tool = Eigen::Vector3d::Zero();
  std::vector<PointSample> points;
};

struct TargetConsensus {
  bool placed = false;
  std::string why_not;  // when !placed and the target has sightings
  Eigen::Vector3d p_in_flange = Eigen::Vector3d::Zero();  // its place's mean, mm
  int support = 0;                                        // sightings in its place
  std::vector<bool> excluded;       // per point: not at the place (all, when not placed)
  std::vector<double> distance_mm;  // per point: from the place (NaN when not placed)
};

// The consensus, one per target in order. The `anchor` target's sightings are all kept (the
// robust start judged its poses whole) and its place is their mean. CHECKs options.Check() and
// anchor < targets.size().
std::vector<TargetConsensus> FindSightingConsensus(const std::vector<TargetSightings>& targets,
                                                   size_t anchor, const Rigid3& sensor_from_base,
                                                   const SightingConsensusOptions& options = {});

}  // namespace tcpcal
