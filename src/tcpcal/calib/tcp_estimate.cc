#include "tcpcal/calib/tcp_estimate.h"

#include <iomanip>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {

const char* TcpMethodName(TcpMethod method) {
  switch (method) {
    case TcpMethod::kPaper:
      return "paper";
    case TcpMethod::kLinear:
      return "linear";
    case TcpMethod::kMaximumLikelihood:
      return "ml";
  }
  return "?";
}

std::optional<TcpMethod> ParseTcpMethod(const std::string& name) {
  if (name == "paper") return TcpMethod::kPaper;
  if (name == "linear") return TcpMethod::kLinear;
  if (name == "ml") return TcpMethod::kMaximumLikelihood;
  return std::nullopt;
}

void TcpEstimate::SetCovariance(const Matrix9d& cov) {
  TCPCAL_CHECK_MSG(cov.allFinite(), "covariance not finite");
  covariance = 0.5 * (cov + cov.transpose());
  tcp_covariance_mm2 = covariance.block<3, 3>(kTcpIndex, kTcpIndex);
  tcp_sigma_mm = tcp_covariance_mm2.diagonal().cwiseMax(0.0).cwiseSqrt();
  tcp_95_radius_mm = GaussianBallRadius(tcp_covariance_mm2, 0.95);
}

std::string TcpEstimate::BriefReport() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  os << "method " << TcpMethodName(method) << ": TCP [" << tcp_in_flange.x() << ", "
     << tcp_in_flange.y() << ", " << tcp_in_flange.z() << "] mm, sigma [" << tcp_sigma_mm.x()
     << ", " << tcp_sigma_mm.y() << ", " << tcp_sigma_mm.z() << "] mm, 95 % radius "
     << tcp_95_radius_mm << " mm; RMS " << rms << " " << residual_unit << " over "
     << poses_used.size() << " poses";
  if (!rejected_poses.empty()) {
    os << "; rejected";
    for (const std::string& id : rejected_poses) os << " " << id;
  }
  for (const std::string& w : warnings) os << "\nwarning: " << w;
  return os.str();
}

}  // namespace tcpcal
