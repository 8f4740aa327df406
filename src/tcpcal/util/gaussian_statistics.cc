#include "tcpcal/util/gaussian_statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

// Regularised lower incomplete gamma P(a, x).
double LowerGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    // Series: converges fast below the mean.
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefactor);
  }
  // Continued fraction for Q(a, x) (modified Lentz).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

// 48-point Gauss-Legendre nodes and weights on [-1, 1], computed once by Newton on P_n.
struct GaussLegendre {
  static constexpr int kN = 48;
  std::array<double, kN> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < kN; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (kN + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = 0.0;
        for (int j = 0; j < kN; ++j) {
          const double p2 = p1;
          p1 = p0;
          p0 = ((2.0 * j + 1.0) * z * p1 - j * p2) / (j + 1);
        }
        dp = kN * (z * p0 - p1) / (z * z - 1.0);
        const double dz = p0 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

const GaussLegendre& Nodes() {
  static const GaussLegendre nodes;
  return nodes;
}

// Beyond 8.5 sigma a standard normal holds < 2e-17: the integration range.
constexpr double kZMax = 8.5;

double StdNormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }

// integral of f(z) phi(z) over z^2 * lambda <= c (c > 0), |z| <= kZMax, with the square-root
// edge at |z| = sqrt(c / lambda) removed by z = b sin(alpha).
template <typename F>
double IntegrateGaussian(double c, double lambda, F&& f) {
  const GaussLegendre& gl = Nodes();
  double sum = 0.0;
  const double b = lambda > 0.0 ? std::sqrt(c / lambda) : std::numeric_limits<double>::infinity();
  if (b <= kZMax) {
    const double half = 0.5 * std::numbers::pi;
    for (int i = 0; i < GaussLegendre::kN; ++i) {
      const double alpha = half * gl.x[i];
      const double z = b * std::sin(alpha);
      sum += gl.w[i] * half * b * std::cos(alpha) * StdNormalPdf(z) * f(z);
    }
  } else {
    for (int i = 0; i < GaussLegendre::kN; ++i) {
      const double z = kZMax * gl.x[i];
      sum += gl.w[i] * kZMax * StdNormalPdf(z) * f(z);
    }
  }
  return sum;
}

// The continued fraction of the regularised incomplete beta I_x(a, b), modified Lentz: converges
// fast for x < (a + 1) / (a + b + 2).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEpsilon = 1e-15;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    // The even step, then the odd one.
    for (const double term : {m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
                              -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0))}) {
      d = 1.0 + term * d;
      if (std::abs(d) < kTiny) d = kTiny;
      c = 1.0 + term / c;
      if (std::abs(c) < kTiny) c = kTiny;
      d = 1.0 / d;
      h *= d * c;
      if (std::abs(d * c - 1.0) < kEpsilon && term < 0.0) return h;
    }
  }
  return h;
}

// I_x(a, b) = P(X <= x) for X ~ Beta(a, b).
double RegularisedIncompleteBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0))
    return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

}  // namespace

double ChiSquareShareProbability(double share, int part, int total) {
  TCPCAL_CHECK(part > 0 && part < total);
  TCPCAL_CHECK(share >= 0.0 && share <= 1.0);
  return 1.0 - RegularisedIncompleteBeta(0.5 * part, 0.5 * (total - part), share);
}

double ChiSquareCdf(double x, int dof) {
  TCPCAL_CHECK(dof >= 1);
  TCPCAL_CHECK(std::isfinite(x));
  return LowerGammaP(0.5 * dof, 0.5 * std::max(x, 0.0));
}

double ChiSquareQuantile(double probability, int dof) {
  TCPCAL_CHECK_MSG(probability > 0.0 && probability < 1.0, "probability=" << probability);
  double lo = 0.0, hi = std::max(1.0, 2.0 * dof);
  while (ChiSquareCdf(hi, dof) < probability) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(mid, dof) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double GaussianBallProbability(const Eigen::Matrix3d& covariance, double radius) {
  TCPCAL_CHECK(covariance.allFinite());
  TCPCAL_CHECK(radius >= 0.0);
  const SymmetricEigen<3> eig(0.5 * (covariance + covariance.transpose()));
  // Ascending; clamp round-off negatives of a semi-definite matrix.
  const double l1 = std::max(eig.eigenvalues()(2), 0.0);
  const double l2 = std::max(eig.eigenvalues()(1), 0.0);
  const double l3 = std::max(eig.eigenvalues()(0), 0.0);
  TCPCAL_CHECK_MSG(eig.eigenvalues()(0) > -1e-9 * std::max(l1, 1e-300),
                   "covariance is not positive semi-definite");
  if (radius == 0.0) return 0.0;
  if (l1 == 0.0) return 1.0;
  const double t = radius * radius;
  const double p = IntegrateGaussian(t, l2, [&](double z2) {
    const double c = t - l2 * z2 * z2;
    if (c <= 0.0) return 0.0;
    return IntegrateGaussian(c, l3, [&](double z3) {
      const double rest = c - l3 * z3 * z3;
      return rest <= 0.0 ? 0.0 : std::erf(std::sqrt(rest / (2.0 * l1)));
    });
  });
  return std::clamp(p, 0.0, 1.0);
}

double GaussianBallRadius(const Eigen::Matrix3d& covariance, double probability) {
  TCPCAL_CHECK_MSG(probability > 0.0 && probability < 1.0, "probability=" << probability);
  const double trace = covariance.trace();
  TCPCAL_CHECK(std::isfinite(trace) && trace >= 0.0);
  if (trace == 0.0) return 0.0;
  // The answer lies between 1.96 sigma_max (needle) and 2.8 sqrt(trace/3)... bracket wide.
  double lo = 0.0, hi = 4.0 * std::sqrt(trace);
  while (GaussianBallProbability(covariance, hi) < probability) hi *= 2.0;
  for (int it = 0; it < 100 && hi - lo > 1e-10 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (GaussianBallProbability(covariance, mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ChiSquareMedian(double dof) {
  TCPCAL_CHECK(dof > 0.0);
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a, 3);
}

}  // namespace tcpcal
