// Probabilities of Gaussian errors that the solvers report and test with: the chi-square
// distribution (outlier tests on whitened residuals) and the radius of the ball that holds a
// given probability of a 3-D Gaussian error (the "95 % radius" of a TCP).
#pragma once

#include <Eigen/Core>

namespace tcpcal {

// P(X <= x) for X ~ chi-square with `dof` degrees of freedom (regularised lower incomplete
// gamma P(dof/2, x/2); series below the mean, continued fraction above, as in Numerical
// Recipes 3rd ed. section 6.2). dof >= 1, x >= 0.
double ChiSquareCdf(double x, int dof);

// The x with ChiSquareCdf(x, dof) = probability, probability in (0, 1). Bisection to 1e-12
// relative; chi-square(3) at 0.95 is 7.814728.
double ChiSquareQuantile(double probability, int dof);

// P(S / T >= share) where T is the sum of `total` independent squared standard normals and S
// the sum of `part` of them (0 < part < total): how often a Gaussian misfit spread evenly over
// `total` directions puts at least `share` of its chi-square into `part` given ones. S / T ~
// Beta(part / 2, (total - part) / 2) (e.g. Johnson, Kotz and Balakrishnan, Continuous
// Univariate Distributions vol. 2, 1995, ch. 25); the regularised incomplete beta function by
// its continued fraction (Numerical Recipes 3rd ed. section 6.4). share in [0, 1].
double ChiSquareShareProbability(double share, int part, int total);

// The median of chi-square(dof) for a real dof > 0, by the Wilson-Hilferty approximation
// dof (1 - 2 / (9 dof))^3 (within 1 % of the exact median for dof >= 1): the scale reference of
// robust chi-square statistics.
double ChiSquareMedian(double dof);

// P(|e| <= radius) for e ~ N(0, covariance), a 3x3 symmetric positive semi-definite covariance.
// |e|^2 = sum_k lambda_k z_k^2 over the covariance's eigenvalues, so the probability is
//   E_{z2,z3}[ erf( sqrt((r^2 - l2 z2^2 - l3 z3^2) / (2 l1)) ) ]  (l1 the largest),
// integrated by Gauss-Legendre quadrature after z = b sin(alpha) substitutions that remove
// the square-root edges; accurate to ~1e-10 for any conditioning.
double GaussianBallProbability(const Eigen::Matrix3d& covariance, double radius);

// The radius of the centred ball holding `probability` of N(0, covariance): for an isotropic
// sigma it is sigma * sqrt(ChiSquareQuantile(p, 3)) (2.796 sigma at 95 %), for a needle-like
// covariance it tends to 1.960 sigma_max. Not 2 sigma: the 3-D radius is larger.
double GaussianBallRadius(const Eigen::Matrix3d& covariance, double probability = 0.95);

}  // namespace tcpcal
