#include "tcpcal/calib/pose_consensus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/robust_statistics.h"

namespace tcpcal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Which candidates a search may use: allowed[i][c].
using Allowed = std::vector<std::vector<bool>>;

// Squared base-frame distance (mm^2) between the two sides of the model for one candidate.
double SquaredDistance(const CellAndTcp& s, const Rigid3& base_from_sensor,
                       const CandidatePose& pose, int c) {
  const Eigen::Vector3d seen = base_from_sensor * pose.candidates_in_sensor[c];
  return (seen - pose.base_from_flange * s.tcp_in_flange).squaredNorm();
}

// Each pose's nearest allowed candidate at a solution: index (-1 without one) and distance^2.
struct Nearest {
  std::vector<int> index;
  std::vector<double> d2;
};

Nearest NearestCandidates(const std::vector<CandidatePose>& poses, const Allowed& allowed,
                          const CellAndTcp& s) {
  const Rigid3 base_from_sensor = s.sensor_from_base.Inverse();
  Nearest out;
  out.index.assign(poses.size(), -1);
  out.d2.assign(poses.size(), kNaN);
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t c = 0; c < poses[i].candidates_in_sensor.size(); ++c) {
      if (!allowed[i][c]) continue;
      const double d2 = SquaredDistance(s, base_from_sensor, poses[i], static_cast<int>(c));
      if (out.index[i] < 0 || d2 < out.d2[i]) out.index[i] = static_cast<int>(c), out.d2[i] = d2;
    }
  }
  return out;
}

std::vector<double> Present(const std::vector<double>& d2) {
  std::vector<double> out;
  for (double v : d2)
    if (!std::isnan(v)) out.push_back(v);
  return out;
}

// The least-median-of-squares scale of 3-D residuals (per axis, mm), with Rousseeuw's
// small-sample factor for a fit of 5 poses' worth of unknowns.
double RobustScaleMm(const std::vector<double>& d2) {
  const std::vector<double> v = Present(d2);
  const double n = static_cast<double>(v.size());
  const double small_sample = n > 5.0 ? 1.0 + 5.0 / (n - 5.0) : 2.0;
  return small_sample * std::sqrt(Median(v) / ChiSquareMedian(3.0));
}

// The RMS spread (mm) of the chosen points across the second axis of their scatter: below a
// millimetre or so they lie on a line or at one point (tilts about the target itself), and the
// rotation of sensor_from_base about that line is not determined by them.
double SecondAxisSpreadMm(const std::vector<CandidatePose>& poses, const std::vector<int>& choice) {
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < poses.size(); ++i)
    if (choice[i] >= 0) points.push_back(poses[i].candidates_in_sensor[choice[i]]);
  if (points.size() < 3) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const SymmetricEigen<3> eig(scatter / static_cast<double>(points.size()));
  return std::sqrt(std::max(eig.eigenvalues()(1), 0.0));
}

StatusOr<CellAndTcp> SolveChosen(const std::vector<CandidatePose>& poses,
                                 const std::vector<int>& choice) {
  std::vector<PointSample> samples;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (choice[i] < 0) continue;
    PointSample s;
    s.id = poses[i].id;
    s.base_from_flange = poses[i].base_from_flange;
    s.kind = poses[i].kind;
    s.p_in_sensor = poses[i].candidates_in_sensor[choice[i]];
    samples.push_back(std::move(s));
  }
  LinearMethodOptions linear;
  linear.compute_covariance = false;
  return SolveLinearMethod(samples, linear);
}

// One search's outcome over the allowed candidates.
struct SearchResult {
  bool found = false;
  CellAndTcp solution;
  std::vector<int> choice;  // the consistent candidate per pose, -1 when none
  double scale_mm = 0.0;
  double data_scale_mm = 0.0;
  int support = 0;
  int hypotheses = 0;
};

// The poses with a candidate inside the gate at `s`, and the scale that gate used.
void Classify(const std::vector<CandidatePose>& poses, const Allowed& allowed,
              const PoseConsensusOptions& options, std::optional<double> fixed_scale_mm,
              SearchResult* r) {
  const Nearest nearest = NearestCandidates(poses, allowed, r->solution);
  r->data_scale_mm = RobustScaleMm(nearest.d2);
  r->scale_mm = fixed_scale_mm
                    ? *fixed_scale_mm
                    : std::clamp(r->data_scale_mm, options.min_scale_mm, options.max_scale_mm);
  const double gate2 = options.inlier_chi2 * r->scale_mm * r->scale_mm;
  r->choice.assign(poses.size(), -1);
  r->support = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (nearest.index[i] >= 0 && nearest.d2[i] <= gate2) {
      r->choice[i] = nearest.index[i];
      ++r->support;
    }
  }
}

// Refit on the consistent poses until the set stops changing.
void Refine(const std::vector<CandidatePose>& poses, const Allowed& allowed,
            const PoseConsensusOptions& options, std::optional<double> fixed_scale_mm,
            SearchResult* r) {
  Classify(poses, allowed, options, fixed_scale_mm, r);
  for (int round = 0; round < 20; ++round) {
    StatusOr<CellAndTcp> refit = SolveChosen(poses, r->choice);
    if (!refit.ok()) return;
    SearchResult next = *r;
    next.solution = *refit;
    Classify(poses, allowed, options, fixed_scale_mm, &next);
    const bool same = next.choice == r->choice;
    *r = std::move(next);
    if (same) return;
  }
}

int RequiredIterations(double good_fraction, int sample_size, const PoseConsensusOptions& o) {
  const double all_good = std::pow(std::clamp(good_fraction, 0.0, 1.0), sample_size);
  if (all_good >= 1.0) return o.min_iterations;
  if (all_good <= 0.0) return o.max_iterations;
  const double n = std::log(1.0 - o.confidence) / std::log(1.0 - all_good);
  return std::clamp(static_cast<int>(std::ceil(n)), o.min_iterations, o.max_iterations);
}

SearchResult Search(const std::vector<CandidatePose>& poses, const Allowed& allowed,
                    const PoseConsensusOptions& options, std::optional<double> fixed_scale_mm) {
  std::vector<int> usable;  // poses with an allowed candidate
  double mean_inverse_candidates = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const int k = static_cast<int>(std::count(allowed[i].begin(), allowed[i].end(), true));
    if (k == 0) continue;
    usable.push_back(static_cast<int>(i));
    mean_inverse_candidates += 1.0 / k;
  }
  SearchResult best;
  if (static_cast<int>(usable.size()) < options.sample_size) return best;
  mean_inverse_candidates /= static_cast<double>(usable.size());
  std::mt19937_64 rng(options.seed);
  double best_score = std::numeric_limits<double>::infinity();
  int required = options.max_iterations;
  int it = 0;
  std::vector<CellAndTcp> hypotheses;
  for (; it < required; ++it) {
    std::vector<int> pick = usable;
    std::shuffle(pick.begin(), pick.end(), rng);
    std::vector<int> choice(poses.size(), -1);
    for (int k = 0; k < options.sample_size; ++k) {
      const int i = pick[k];
      std::vector<int> allowed_c;
      for (size_t c = 0; c < allowed[i].size(); ++c)
        if (allowed[i][c]) allowed_c.push_back(static_cast<int>(c));
      choice[i] = allowed_c[std::uniform_int_distribution<size_t>(0, allowed_c.size() - 1)(rng)];
    }
    // A degenerate set fits itself with any rotation about its line, and would explain the
    // poses like it (all the tilts about the target) better than the poses that fix it.
    if (SecondAxisSpreadMm(poses, choice) < options.min_point_spread_mm) continue;
    const StatusOr<CellAndTcp> hypothesis = SolveChosen(poses, choice);
    if (!hypothesis.ok()) continue;
    hypotheses.push_back(*hypothesis);
    const double score = Median(Present(NearestCandidates(poses, allowed, *hypothesis).d2));
    if (!(score < best_score)) continue;
    best_score = score;
    best.found = true;
    best.solution = *hypothesis;
    Classify(poses, allowed, options, fixed_scale_mm, &best);
    const double good = static_cast<double>(best.support) / usable.size();
    required = RequiredIterations(good * mean_inverse_candidates, options.sample_size, options);
  }
  best.hypotheses = it;
  if (!best.found) return best;
  // The least median picks the scale; the hypothesis is the one that most poses support at that
  // scale (the truncated-quadratic cost of MSAC, Torr & Zisserman 2000). With few poses the
  // median is a pose of the random set itself, and a set that is nearly degenerate (its tilts
  // about one axis) fits itself best while sliding the TCP along the axis it does not fix; the
  // poses that fix it then count against it. A hypothesis from a random set carries that set's
  // noise into every other pose, so the best few are refined (the local optimisation of
  // LO-RANSAC, Chum et al. 2003) and compared again, at the smallest scale any of them shows.
  const auto msac = [&](const CellAndTcp& h, double scale_mm) {
    const double gate2 = options.inlier_chi2 * scale_mm * scale_mm;
    double cost = 0.0;
    for (double d2 : Present(NearestCandidates(poses, allowed, h).d2)) cost += std::min(d2, gate2);
    return cost;
  };
  std::vector<std::pair<double, size_t>> ranked;
  for (size_t k = 0; k < hypotheses.size(); ++k)
    ranked.push_back({msac(hypotheses[k], best.scale_mm), k});
  std::sort(ranked.begin(), ranked.end());
  constexpr size_t kRefined = 8;
  std::vector<SearchResult> refined;
  double common_scale_mm = std::numeric_limits<double>::infinity();
  for (size_t r = 0; r < ranked.size() && r < kRefined; ++r) {
    SearchResult candidate = best;
    candidate.solution = hypotheses[ranked[r].second];
    Refine(poses, allowed, options, fixed_scale_mm, &candidate);
    if (SecondAxisSpreadMm(poses, candidate.choice) < options.min_point_spread_mm) continue;
    common_scale_mm = std::min(common_scale_mm, candidate.scale_mm);
    refined.push_back(std::move(candidate));
  }
  // Every refined set degenerate: no consensus that fixes the cell.
  if (refined.empty()) best.found = false;
  double best_cost = std::numeric_limits<double>::infinity();
  for (SearchResult& candidate : refined) {
    const double cost = msac(candidate.solution, common_scale_mm);
    if (cost < best_cost) {
      best_cost = cost;
      const int hypotheses_tried = best.hypotheses;
      best = std::move(candidate);
      best.hypotheses = hypotheses_tried;
    }
  }
  return best;
}

std::string Joined(const std::vector<CandidatePose>& poses, const std::vector<int>& which) {
  std::string out;
  for (int i : which) out += (out.empty() ? "" : ", ") + poses[i].id;
  return out;
}

}  // namespace

void PoseConsensusOptions::Check() const {
  TCPCAL_CHECK(sample_size >= 5);
  TCPCAL_CHECK(min_iterations >= 1 && max_iterations >= min_iterations);
  TCPCAL_CHECK(confidence > 0.0 && confidence < 1.0);
  TCPCAL_CHECK(inlier_chi2 > 0.0);
  TCPCAL_CHECK(std::isfinite(min_scale_mm) && min_scale_mm > 0.0);
  TCPCAL_CHECK(std::isfinite(max_scale_mm) && max_scale_mm >= min_scale_mm);
  TCPCAL_CHECK(min_support_margin >= 1);
  TCPCAL_CHECK(min_support >= sample_size);
  TCPCAL_CHECK(std::isfinite(min_point_spread_mm) && min_point_spread_mm >= 0.0);
}

StatusOr<PoseConsensus> FindPoseConsensus(const std::vector<CandidatePose>& poses,
                                          const PoseConsensusOptions& options) {
  options.Check();
  const int n = static_cast<int>(poses.size());
  Allowed all(n);
  int with_candidates = 0;
  for (int i = 0; i < n; ++i) {
    all[i].assign(poses[i].candidates_in_sensor.size(), true);
    if (!poses[i].candidates_in_sensor.empty()) ++with_candidates;
  }
  if (with_candidates < options.min_support) {
    std::ostringstream os;
    os << "too few poses with a candidate: have " << with_candidates << ", need "
       << options.min_support;
    return Degenerate(os.str());
  }
  const SearchResult winner = Search(poses, all, options, std::nullopt);
  if (!winner.found) return Degenerate("no random set of poses gives a solvable design");
  if (winner.support < options.min_support) {
    std::ostringstream os;
    os << "the largest consistent set holds " << winner.support << " poses, " << options.min_support
       << " needed";
    return Degenerate(os.str());
  }

  PoseConsensus out;
  out.solution = winner.solution;
  out.scale_mm = winner.scale_mm;
  out.data_scale_mm = winner.data_scale_mm;
  out.support = winner.support;
  out.hypotheses = winner.hypotheses;
  out.choice.assign(n, PoseConsensus::kOutside);
  out.distance_mm.assign(n, kNaN);
  const Rigid3 base_from_sensor = winner.solution.sensor_from_base.Inverse();
  const double gate2 = options.inlier_chi2 * winner.scale_mm * winner.scale_mm;
  std::vector<int> ambiguous;  // poses whose choice is one of several candidates
  Allowed alternative = all;
  for (int i = 0; i < n; ++i) {
    const CandidatePose& pose = poses[i];
    if (pose.candidates_in_sensor.empty()) {
      out.choice[i] = PoseConsensus::kNoCandidate;
      continue;
    }
    int inside = 0;
    double nearest2 = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < pose.candidates_in_sensor.size(); ++c) {
      const double d2 = SquaredDistance(winner.solution, base_from_sensor, pose, c);
      nearest2 = std::min(nearest2, d2);
      if (d2 <= gate2) ++inside;
    }
    out.distance_mm[i] = std::sqrt(nearest2);
    if (inside > 1) {
      out.choice[i] = PoseConsensus::kUnresolved;
    } else if (winner.choice[i] >= 0) {
      out.choice[i] = winner.choice[i];
      if (pose.candidates_in_sensor.size() > 1) {
        ambiguous.push_back(i);
        alternative[i][winner.choice[i]] = false;
      }
    }
  }
  if (ambiguous.empty()) return out;
  // The unambiguous poses are the only evidence of which rigid point is the target: they must
  // agree with the choice. Some can be a twin picked while the target was hidden; when as many
  // of them disagree as agree (within the margin), the choice is not made.
  int anchors_in = 0, anchors_out = 0;
  for (int i = 0; i < n; ++i) {
    if (poses[i].candidates_in_sensor.size() != 1) continue;
    (out.choice[i] >= 0 ? anchors_in : anchors_out) += 1;
  }
  if (anchors_in < anchors_out + options.min_support_margin) {
    std::ostringstream os;
    os << "the unambiguous poses disagree about the choice at the poses with several candidates ("
       << Joined(poses, ambiguous) << "): " << anchors_in << " fit it, " << anchors_out
       << " do not";
    out.tie = os.str();
    for (int i : ambiguous) out.choice[i] = PoseConsensus::kUnresolved;
    out.support = static_cast<int>(
        std::count_if(out.choice.begin(), out.choice.end(), [](int c) { return c >= 0; }));
    return out;
  }
  // The tie check (file comment): the best labelling without the winner's ambiguous choices,
  // counted at the winner's scale.
  const SearchResult other = Search(poses, alternative, options, winner.scale_mm);
  out.hypotheses += other.hypotheses;
  if (other.found && other.support > winner.support - options.min_support_margin) {
    std::ostringstream os;
    os << "another choice at the poses with several candidates (" << Joined(poses, ambiguous)
       << ") is consistent with " << other.support << " poses, against " << winner.support;
    out.tie = os.str();
    for (int i : ambiguous) out.choice[i] = PoseConsensus::kUnresolved;
    out.support = static_cast<int>(
        std::count_if(out.choice.begin(), out.choice.end(), [](int c) { return c >= 0; }));
  }
  return out;
}

}  // namespace tcpcal
