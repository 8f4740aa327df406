#include "tcpcal/calib/sighting_consensus.h"

#include <cmath>
#include <functional>
#include <limits>

#include "tcpcal/util/check.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

struct Place {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  std::vector<int> members;
};

// The unassigned points within `gate_mm` of `center`.
std::vector<int> Near(const std::vector<Eigen::Vector3d>& q, const std::vector<bool>& taken,
                      const Eigen::Vector3d& center, double gate_mm) {
  std::vector<int> out;
  for (size_t i = 0; i < q.size(); ++i)
    if (!taken[i] && (q[i] - center).norm() <= gate_mm) out.push_back(static_cast<int>(i));
  return out;
}

Eigen::Vector3d Mean(const std::vector<Eigen::Vector3d>& q, const std::vector<int>& members) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i : members) sum += q[i];
  return sum / static_cast<double>(members.size());
}

// The places, largest first: each time, the point whose gate holds most of the points left
// seeds one, re-centred once on its members' mean.
std::vector<Place> Places(const std::vector<Eigen::Vector3d>& q, double gate_mm) {
  std::vector<Place> places;
  std::vector<bool> taken(q.size(), false);
  for (size_t left = q.size(); left > 0;) {
    Place best;
    for (size_t i = 0; i < q.size(); ++i) {
      if (taken[i]) continue;
      const std::vector<int> seed = Near(q, taken, q[i], gate_mm);
      Place place;
      place.members = Near(q, taken, Mean(q, seed), gate_mm);
      if (place.members.empty()) place.members = seed;
      place.center = Mean(q, place.members);
      if (place.members.size() > best.members.size()) best = place;
    }
    for (int i : best.members) taken[i] = true;
    left -= best.members.size();
    places.push_back(std::move(best));
  }
  return places;
}

// The places a target may be at: those seen at least twice (the tool's own features), or, for
// a target seen once, that one sighting.
std::vector<Place> Candidates(const std::vector<Place>& places, size_t num_points) {
  std::vector<Place> out;
  for (const Place& p : places)
    if (p.members.size() >= 2 || num_points == 1) out.push_back(p);
  return out;
}

}  // namespace

void SightingConsensusOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(gate_mm) && gate_mm > 0.0);
  TCPCAL_CHECK(std::isfinite(max_distance_mismatch_mm) && max_distance_mismatch_mm > 0.0);
  TCPCAL_CHECK(std::isfinite(max_distance_fraction) && max_distance_fraction >= 0.0);
}

std::vector<TargetConsensus> FindSightingConsensus(const std::vector<TargetSightings>& targets,
                                                   size_t anchor, const Rigid3& sensor_from_base,
                                                   const SightingConsensusOptions& options) {
  options.Check();
  TCPCAL_CHECK(anchor < targets.size());
  const size_t n = targets.size();
  const Rigid3 base_from_sensor = sensor_from_base.Inverse();
  std::vector<std::vector<Eigen::Vector3d>> q(n);
  std::vector<std::vector<Place>> candidates(n);
  for (size_t k = 0; k < n; ++k) {
    for (const PointSample& p : targets[k].points)
      q[k].push_back(p.base_from_flange.Inverse() * (base_from_sensor * p.p_in_sensor));
    if (q[k].empty()) continue;
    if (k == anchor) {
      Place all;
      for (size_t i = 0; i < q[k].size(); ++i) all.members.push_back(static_cast<int>(i));
      all.center = Mean(q[k], all.members);
      candidates[k] = {all};
    } else {
      candidates[k] = Candidates(Places(q[k], options.gate_mm), q[k].size());
    }
  }
  // Every choice of one candidate place (or none) per target whose places all lie at the
  // declared distances from one another; the choices placing the most targets are kept.
  const auto fits = [&](size_t k, const Place& a, size_t m, const Place& b) {
    const double tool = (targets[k].p_in_tool - targets[m].p_in_tool).norm();
    const double seen = (a.center - b.center).norm();
    return std::abs(seen - tool) <=
           options.max_distance_mismatch_mm + options.max_distance_fraction * tool;
  };
  std::vector<int> current(n, -1);
  std::vector<std::vector<int>> best;
  int best_placed = -1;
  std::function<void(size_t, int)> search = [&](size_t k, int placed) {
    if (k == n) {
      if (placed > best_placed) best_placed = placed, best.clear();
      if (placed == best_placed) best.push_back(current);
      return;
    }
    for (size_t c = 0; c < candidates[k].size(); ++c) {
      bool ok = true;
      for (size_t m = 0; m < k && ok; ++m)
        ok = current[m] < 0 || fits(k, candidates[k][c], m, candidates[m][current[m]]);
      if (!ok) continue;
      current[k] = static_cast<int>(c);
      search(k + 1, placed + 1);
    }
    current[k] = -1;
    if (k != anchor || candidates[k].empty()) search(k + 1, placed);
  };
  search(0, 0);

  std::vector<TargetConsensus> out(n);
  for (size_t k = 0; k < n; ++k) {
    TargetConsensus& c = out[k];
    const size_t num = q[k].size();
    c.excluded.assign(num, true);
    c.distance_mm.assign(num, std::numeric_limits<double>::quiet_NaN());
    if (num == 0) continue;
    int choice = best.empty() ? -1 : best.front()[k];
    for (const std::vector<int>& b : best) {
      if (b[k] != choice) choice = -2;
    }
    if (choice < 0) {
      const int places = static_cast<int>(candidates[k].size());
      if (choice == -2) {
        c.why_not = "two of its places on the flange fit the tool's geometry";
      } else if (places == 0) {
        c.why_not = "no two of its " + std::to_string(num) +
                    " sightings put it at one place on the flange (within " +
                    FormatSignificant(options.gate_mm) + " mm)";
      } else {
        c.why_not = "none of the " + std::to_string(places) +
                    " places its sightings put it at on the flange lies at the tool's distances " +
                    "from the other targets";
      }
      continue;
    }
    const Place& place = candidates[k][choice];
    c.placed = true;
    c.p_in_flange = place.center;
    for (size_t i = 0; i < num; ++i) {
      c.distance_mm[i] = (q[k][i] - place.center).norm();
      c.excluded[i] = k != anchor && c.distance_mm[i] > options.gate_mm;
      c.support += c.excluded[i] ? 0 : 1;
    }
  }
  return out;
}

}  // namespace tcpcal
