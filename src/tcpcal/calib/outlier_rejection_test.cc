// The outlier loop the ML and tool-frame solvers share, on a fake solver whose poses' fits the
// test sets: the order of solves, who is rejected and in what order (mixed dofs by tail
// probability, gross outliers by chi2), the two reasons to keep a pose, and the messages.
#include "tcpcal/calib/outlier_rejection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Poses with set fits; every solve is recorded, and `refit` (if set) may change the fits after
// a solve, as a real re-solve would.
struct FakeSolver {
  std::vector<PoseChiSquare> fits;
  struct Call {
    std::vector<bool> used;
    bool robust = false;
  };
  std::vector<Call> solves;
  std::vector<std::vector<bool>> observability_checks;
  std::function<Status(const std::vector<bool>&)> observable = [](const std::vector<bool>&) {
    return Status::Ok();
  };
  std::function<void(FakeSolver*)> refit;
  // What the systematic-error check answers (asked once, at the first solve).
  std::string systematic_error;
  int systematic_checks = 0;
  int fail_on_solve = -1;  // index of a solve that fails

  OutlierRejectionCallbacks Callbacks() {
    return {.solve =
                [this](const std::vector<bool>& used, bool robust) {
                  solves.push_back({used, robust});
                  if (static_cast<int>(solves.size()) - 1 == fail_on_solve)
                    return NotConverged("the fake solve failed");
                  if (refit) refit(this);
                  return Status::Ok();
                },
            .fit = [this](int i) { return fits[i]; },
            .observable =
                [this](const std::vector<bool>& used) {
                  observability_checks.push_back(used);
                  return observable(used);
                },
            .systematic =
                [this](const std::vector<bool>&) {
                  ++systematic_checks;
                  return systematic_error;
                }};
  }
};

std::vector<std::string> Ids(int n) {
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) ids.push_back("p" + std::to_string(i));
  return ids;
}

// A pose that fits as a typical good pose does: chi2 at the median of chi-square(dof), well
// inside the test (the 99.9 % quantile is 18.47 for dof 4), and a data scale of 1.
PoseChiSquare Good(int dof = 4) { return {ChiSquareMedian(dof), dof, 0.1}; }

TEST(OutlierRejection, RejectsTheWorstOneAtATimeThenSolvesPlainly) {
  FakeSolver fake;
  fake.fits.assign(8, Good());
  fake.fits[2] = {500.0, 4, 2.5};
  fake.fits[5] = {90.0, 4, 1.2};
  OutlierRejectionOptions options;
  const StatusOr<OutlierRejection> r = SolveRejectingOutliers(Ids(8), options, fake.Callbacks());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p2", "p5"));
  EXPECT_FALSE(r->used[2]);
  EXPECT_FALSE(r->used[5]);
  EXPECT_EQ(std::count(r->used.begin(), r->used.end(), true), 6);
  // Robust first solve, one robust re-solve per rejection, a plain final one.
  ASSERT_EQ(fake.solves.size(), 4u);
  EXPECT_TRUE(fake.solves[0].robust);
  EXPECT_TRUE(fake.solves[1].robust);
  EXPECT_FALSE(fake.solves[1].used[2]);
  EXPECT_TRUE(fake.solves[1].used[5]);
  EXPECT_TRUE(fake.solves[2].robust);
  EXPECT_FALSE(fake.solves[3].robust);
  EXPECT_EQ(fake.solves[3].used, r->used);
  // The observability of each trial design was asked, without the pose.
  ASSERT_EQ(fake.observability_checks.size(), 2u);
  EXPECT_FALSE(fake.observability_checks[0][2]);
  EXPECT_TRUE(fake.observability_checks[0][5]);
  ASSERT_EQ(r->verdicts.size(), 2u);
  EXPECT_EQ(r->verdicts[0].index, 2);
  EXPECT_NEAR(r->verdicts[0].threshold, ChiSquareQuantile(1.0 - 1e-3, 4), 1e-9);
  EXPECT_EQ(r->Warnings()[0],
            "rejected pose p2 as an outlier: chi2 500 > 18.47 (dof 4, p < 0.001), RMS residual "
            "2.5 px");
}

// A systematic error the solver sees at the first solve (e.g. residuals that grow with the
// pose's rotation) makes the test look only for gross outliers: a pose 5 x the threshold is
// kept, one 200 x beyond it is still rejected; the check is asked once.
TEST(OutlierRejection, ASystematicErrorAtTheFirstSolveLeavesOnlyGrossOutliersToReject) {
  FakeSolver fake;
  fake.fits.assign(8, Good());
  fake.fits[2] = {5000.0, 4, 25.0};
  fake.fits[5] = {90.0, 4, 1.2};
  fake.systematic_error = "the residuals grow with the pose's rotation";
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(8), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p2"));
  EXPECT_TRUE(r->used[5]);
  EXPECT_EQ(fake.systematic_checks, 1);
  EXPECT_EQ(r->not_tested,
            "the poses were tested only for gross outliers: the residuals grow with the pose's "
            "rotation");
  // Without it both are rejected.
  FakeSolver plain;
  plain.fits = fake.fits;
  EXPECT_THAT(
      SolveRejectingOutliers(Ids(8), OutlierRejectionOptions{}, plain.Callbacks())->RejectedIds(),
      ElementsAre("p2", "p5"));
}

// A noise model set ten times too low (or a robot whose kinematic model is off) inflates every
// pose alike: the test follows the data's scale and keeps them all, while a pose far from the
// bulk is still rejected; with the noise model's scale every pose would fail.
TEST(OutlierRejection, UniformlyInflatedPosesKeepTheirPlaceAtTheDataScale) {
  FakeSolver fake;
  fake.fits.assign(10, {100.0 * ChiSquareMedian(4), 4, 1.0});
  fake.fits[4] = {100.0 * ChiSquareQuantile(0.99, 4), 4, 4.0};  // inside, at the scale
  fake.fits[7] = {1e6, 4, 500.0};                               // far outside
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(10), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p7"));
  EXPECT_NEAR(r->scale2, 100.0, 1e-6);
  EXPECT_THAT(r->Warnings()[0], HasSubstr("at the residuals' own scale 100 x"));

  FakeSolver model_scale;
  model_scale.fits = fake.fits;
  OutlierRejectionOptions no_scale;
  no_scale.scale_from_data = false;
  no_scale.min_poses = 9;
  const StatusOr<OutlierRejection> m =
      SolveRejectingOutliers(Ids(10), no_scale, model_scale.Callbacks());
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->verdicts.size(), 2u);  // p7 rejected, then the next kept only by min_poses
  EXPECT_TRUE(m->verdicts[0].rejected);
  EXPECT_FALSE(m->verdicts[1].rejected);
}

// A robot whose kinematic model is off: every residual inflated (the median 3x the model in
// chi-square) and the tilts' most (30x the median, as seed 41 of the simulated cell with 0.3 mm /
// 0.03 deg kinematic errors shows). The poses are tested only for gross outliers, so the tilts
// stay; a pose 10^4 x the median is still rejected.
TEST(OutlierRejection, ASystematicErrorThatGrowsWithTheTiltKeepsTheTilts) {
  FakeSolver fake;
  const double median = 3.0 * ChiSquareMedian(4);
  fake.fits.assign(12, {median, 4, 1.0});
  for (int i = 6; i < 12; ++i) fake.fits[i] = {median * (1.0 + 5.0 * (i - 6)), 4, 2.0};
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(12), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->RejectedIds().empty());
  EXPECT_THAT(r->not_tested, HasSubstr("tested only for gross outliers"));
  EXPECT_THAT(r->Warnings().back(), HasSubstr("the residuals are 1.73 x the noise model"));

  FakeSolver gross;
  gross.fits = fake.fits;
  gross.fits[3] = {1e4 * median, 4, 100.0};
  const StatusOr<OutlierRejection> g =
      SolveRejectingOutliers(Ids(12), OutlierRejectionOptions{}, gross.Callbacks());
  ASSERT_TRUE(g.ok());
  EXPECT_THAT(g->RejectedIds(), ElementsAre("p3"));

  // Residuals that fit the model: the fine test, at p = 1e-3.
  FakeSolver fits;
  fits.fits.assign(12, Good());
  fits.fits[5] = {40.0, 4, 1.0};
  const StatusOr<OutlierRejection> f =
      SolveRejectingOutliers(Ids(12), OutlierRejectionOptions{}, fits.Callbacks());
  ASSERT_TRUE(f.ok());
  EXPECT_THAT(f->RejectedIds(), ElementsAre("p5"));
  EXPECT_TRUE(f->not_tested.empty());
}

TEST(OutlierRejection, StopsWhenTheWorstPassesAndOffTestsNothing) {
  FakeSolver fake;
  fake.fits.assign(6, Good());
  fake.fits[3] = {18.0, 4, 0.3};  // just inside the 99.9 % quantile (18.47)
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(6), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->verdicts.empty());
  EXPECT_EQ(fake.solves.size(), 2u);

  FakeSolver off;
  off.fits.assign(6, {1e6, 4, 50.0});
  OutlierRejectionOptions no;
  no.reject_outliers = false;
  const StatusOr<OutlierRejection> plain = SolveRejectingOutliers(Ids(6), no, off.Callbacks());
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->verdicts.empty());
  ASSERT_EQ(off.solves.size(), 2u);
  EXPECT_FALSE(off.solves[0].robust);
  EXPECT_FALSE(off.solves[1].robust);
}

TEST(OutlierRejection, MixedDofsAreRankedByTailProbability) {
  // p0: 4 dof, chi2 25; p1: 12 dof, chi2 34. By chi2 p1 is worse, by probability p0 is.
  FakeSolver fake;
  fake.fits.assign(7, Good(8));
  fake.fits[0] = {25.0, 4, 1.0};
  fake.fits[1] = {34.0, 12, 1.0};
  ASSERT_LT(1.0 - ChiSquareCdf(25.0, 4), 1.0 - ChiSquareCdf(34.0, 12));
  ASSERT_GT(34.0, ChiSquareQuantile(1.0 - 1e-3, 12));  // p1 fails too
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(7), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p0", "p1"));
  EXPECT_THAT(r->Warnings()[1], HasSubstr("(dof 12, p < 0.001)"));
}

TEST(OutlierRejection, GrossOutliersGoLargestPerDofFirstAndUnpredictableFirstOfAll) {
  // Their tail probabilities all underflow to 0: chi2 per dof decides (1.25e4 for p4, 5e3 for
  // p7, 833 for p1).
  FakeSolver fake;
  fake.fits.assign(9, Good());
  fake.fits[1] = {1e4, 12, 5.0};
  fake.fits[4] = {1e5, 8, 20.0};
  fake.fits[6] = {std::numeric_limits<double>::infinity(), 4,
                  std::numeric_limits<double>::quiet_NaN()};
  fake.fits[7] = {2e4, 4, 7.0};
  ASSERT_EQ(1.0 - ChiSquareCdf(1e4, 12), 0.0);
  ASSERT_EQ(1.0 - ChiSquareCdf(1e5, 8), 0.0);
  ASSERT_EQ(1.0 - ChiSquareCdf(2e4, 4), 0.0);
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(9), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p6", "p4", "p7", "p1"));
}

TEST(OutlierRejection, KeepsAPoseRatherThanGoBelowTheMinimum) {
  FakeSolver fake;
  fake.fits.assign(6, Good());
  fake.fits[0] = {300.0, 4, 3.0};
  fake.fits[1] = {200.0, 4, 2.0};
  OutlierRejectionOptions options;
  options.min_poses = 5;
  options.residual_unit = "mm";
  const StatusOr<OutlierRejection> r = SolveRejectingOutliers(Ids(6), options, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p0"));
  ASSERT_EQ(r->verdicts.size(), 2u);
  EXPECT_THAT(r->Warnings()[0], HasSubstr("RMS residual 3 mm"));
  EXPECT_FALSE(r->verdicts[1].rejected);
  EXPECT_EQ(r->Warnings()[1],
            "pose p1 fails the outlier test (chi2 200 > 18.5, dof 4) but was kept: rejecting it "
            "would leave fewer than 5 poses");
  EXPECT_TRUE(r->used[1]);
}

TEST(OutlierRejection, KeepsAPoseWithoutWhichTheDesignIsUnobservable) {
  FakeSolver fake;
  fake.fits.assign(8, Good());
  fake.fits[3] = {400.0, 4, 3.0};
  fake.fits[4] = {100.0, 4, 1.0};
  // Pose 3 is the only tilt about the second axis.
  fake.observable = [](const std::vector<bool>& used) {
    return used[3] ? Status::Ok() : Degenerate("the TCP is unobservable: add a tilt about Y");
  };
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(8), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  // The loop stops at the kept pose: the next worst is not tried (as before the merge).
  EXPECT_TRUE(r->RejectedIds().empty());
  ASSERT_EQ(r->verdicts.size(), 1u);
  EXPECT_EQ(r->Warnings()[0],
            "pose p3 fails the outlier test (chi2 400) but was kept: without it the TCP is "
            "unobservable: add a tilt about Y");
  EXPECT_EQ(fake.solves.size(), 2u);
}

TEST(OutlierRejection, ReSolvesBetweenRejectionsAndPassesAFailedSolveOn) {
  // The refit after the first rejection clears the second suspect: only one rejection.
  FakeSolver fake;
  fake.fits.assign(7, Good());
  fake.fits[0] = {1000.0, 4, 4.0};
  fake.fits[1] = {60.0, 4, 1.0};
  fake.refit = [](FakeSolver* f) {
    if (f->solves.size() == 2) f->fits[1] = Good();
  };
  const StatusOr<OutlierRejection> r =
      SolveRejectingOutliers(Ids(7), OutlierRejectionOptions{}, fake.Callbacks());
  ASSERT_TRUE(r.ok());
  EXPECT_THAT(r->RejectedIds(), ElementsAre("p0"));

  FakeSolver failing;
  failing.fits = fake.fits;
  failing.fits[1] = {60.0, 4, 1.0};
  failing.fail_on_solve = 1;  // the re-solve after the first rejection
  const StatusOr<OutlierRejection> failed =
      SolveRejectingOutliers(Ids(7), OutlierRejectionOptions{}, failing.Callbacks());
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kNotConverged);
}

TEST(OutlierRejection, AfterRejectionsSaysHowManyAndWhich) {
  const Status d = Degenerate("the tool frame is not determined");
  EXPECT_EQ(AfterRejections(d, {}).message(), d.message());
  EXPECT_TRUE(AfterRejections(Status::Ok(), {"p1"}).ok());
  const Status after = AfterRejections(d, {"p1", "p4"});
  EXPECT_EQ(after.code(), StatusCode::kDegenerate);
  EXPECT_THAT(after.message(),
              HasSubstr("(after rejecting 2 poses as outliers: p1, p4; that many rejections "
                        "usually mean a systematic error"));
}

}  // namespace
}  // namespace tcpcal
