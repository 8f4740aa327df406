#include "tcpcal/sim/board.h"

#include <Eigen/Geometry>
#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Axis-aligned rectangle in the board plane, mm.
struct PlaneRect {
  double x0, y0, x1, y1;
  bool Contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

// Where the pattern's ink may be: the squares of a chessboard (one square beyond the inner
// corners on every side), the dot centres of a circle grid.
PlaneRect PatternRect(const Board& board) {
  const double s = board.spacing_mm;
  switch (board.type) {
    case BoardType::kChessboard:
      return {-s, -s, board.cols * s, board.rows * s};
    case BoardType::kSymmetricCircles:
      return {0.0, 0.0, (board.cols - 1) * s, (board.rows - 1) * s};
    case BoardType::kAsymmetricCircles:
      return {0.0, 0.0, (2 * (board.cols - 1) + 1) * s, (board.rows - 1) * s};
  }
  TCPCAL_CHECK_MSG(false, "unknown board type");
  return {};
}

PlaneRect PaperRect(const Board& board) {
  const PlaneRect p = PatternRect(board);
  return {p.x0 - board.margin_mm, p.y0 - board.margin_mm, p.x1 + board.margin_mm,
          p.y1 + board.margin_mm};
}

// True when board-plane point (x, y) is inked.
bool IsInk(const Board& board, double x, double y) {
  const double s = board.spacing_mm;
  if (board.type == BoardType::kChessboard) {
    if (!PatternRect(board).Contains(x, y)) return false;
    // The square left of and above the first inner corner, (-1, -1), is black.
    const long i = static_cast<long>(std::floor(x / s));
    const long j = static_cast<long>(std::floor(y / s));
    return (i + j) % 2 == 0;
  }
  // Circle grids: the only dot that can hold (x, y) is in the nearest row (dots are narrower
  // than the row pitch, Board::Check), at the nearest position along it.
  const long row = std::lround(y / s);
  if (row < 0 || row >= board.rows) return false;
  const long col = board.type == BoardType::kSymmetricCircles
                       ? std::lround(x / s)
                       : std::lround((x / s - static_cast<double>(row % 2)) / 2.0);
  if (col < 0 || col >= board.cols) return false;
  const double cx = board.type == BoardType::kSymmetricCircles ? col * s : (2 * col + row % 2) * s;
  const double r = 0.5 * board.dot_diameter_mm;
  return std::hypot(x - cx, y - row * s) <= r;
}

}  // namespace

void Board::Check() const {
  TCPCAL_CHECK_MSG(cols >= 2 && rows >= 2, "board pattern " << cols << "x" << rows);
  TCPCAL_CHECK_MSG(std::isfinite(spacing_mm) && spacing_mm > 0.0, "spacing_mm=" << spacing_mm);
  TCPCAL_CHECK_MSG(std::isfinite(margin_mm) && margin_mm >= 0.0, "margin_mm=" << margin_mm);
  if (type != BoardType::kChessboard) {
    TCPCAL_CHECK_MSG(
        std::isfinite(dot_diameter_mm) && dot_diameter_mm > 0.0 && dot_diameter_mm < spacing_mm,
        "dot_diameter_mm=" << dot_diameter_mm << " must be in (0, spacing_mm=" << spacing_mm
                           << ")");
    TCPCAL_CHECK_MSG(margin_mm > 0.5 * dot_diameter_mm,
                     "margin_mm=" << margin_mm << " cuts the outer dots (diameter "
                                  << dot_diameter_mm << " mm)");
  }
}

std::vector<Eigen::Vector3d> BoardObjectPoints(const Board& board) {
  board.Check();
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(board.cols) * board.rows);
  const double s = board.spacing_mm;
  for (int i = 0; i < board.rows; ++i) {
    for (int j = 0; j < board.cols; ++j) {
      const double x = board.type == BoardType::kAsymmetricCircles ? (2 * j + i % 2) * s : j * s;
      points.emplace_back(x, i * s, 0.0);
    }
  }
  return points;
}

std::array<Eigen::Vector3d, 4> BoardSheetCorners(const Board& board) {
  board.Check();
  const PlaneRect paper = PaperRect(board);
  return {Eigen::Vector3d(paper.x0, paper.y0, 0.0), Eigen::Vector3d(paper.x1, paper.y0, 0.0),
          Eigen::Vector3d(paper.x1, paper.y1, 0.0), Eigen::Vector3d(paper.x0, paper.y1, 0.0)};
}

std::optional<ScenePrimitive> MakeBoardPrimitive(const Camera& camera, const Board& board,
                                                 const Rigid3& camera_from_board,
                                                 const RenderOptions& options) {
  board.Check();
  const Eigen::Matrix3d rotation = camera_from_board.RotationMatrix();
  const Eigen::Vector3d origin = camera_from_board.translation;
  const Eigen::Vector3d normal = rotation.col(2);
  // The printed side faces -z: the camera (at the origin) sees it when t . n > 0.
  if (!(origin.dot(normal) > 0.0)) return std::nullopt;

  const PlaneRect paper = PaperRect(board);
  const auto in_camera = [&](double x, double y) {
    return Eigen::Vector3d(rotation.col(0) * x + rotation.col(1) * y + origin);
  };
  const Eigen::Vector3d corners[4] = {in_camera(paper.x0, paper.y0), in_camera(paper.x1, paper.y0),
                                      in_camera(paper.x1, paper.y1), in_camera(paper.x0, paper.y1)};
  int in_front = 0;
  for (const Eigen::Vector3d& c : corners) in_front += c.z() > 0.0 ? 1 : 0;
  if (in_front == 0) return std::nullopt;
  TCPCAL_CHECK_MSG(in_front == 4, "the board straddles the camera plane: keep it in front");

  ScenePrimitive primitive;
  const auto add_curve = [&](const std::function<Eigen::Vector3d(double)>& p_at) {
    std::optional<std::vector<Eigen::Vector2d>> polyline = ProjectCurve(camera, p_at);
    TCPCAL_CHECK_MSG(polyline.has_value(),
                     "the board reaches beyond the lens model's valid field of view (past the "
                     "fold of the distortion polynomial)");
    primitive.edges_px.push_back(std::move(*polyline));
  };
  const auto add_segment = [&](double xa, double ya, double xb, double yb) {
    add_curve([&](double s) { return in_camera(xa + s * (xb - xa), ya + s * (yb - ya)); });
  };
  // The paper's edge (where paper meets the dark surround).
  add_segment(paper.x0, paper.y0, paper.x1, paper.y0);
  add_segment(paper.x1, paper.y0, paper.x1, paper.y1);
  add_segment(paper.x1, paper.y1, paper.x0, paper.y1);
  add_segment(paper.x0, paper.y1, paper.x0, paper.y0);

  const double s = board.spacing_mm;
  if (board.type == BoardType::kChessboard) {
    const PlaneRect p = PatternRect(board);
    for (int k = -1; k <= board.cols; ++k) add_segment(k * s, p.y0, k * s, p.y1);
    for (int k = -1; k <= board.rows; ++k) add_segment(p.x0, k * s, p.x1, k * s);
  } else {
    const double r = 0.5 * board.dot_diameter_mm;
    for (const Eigen::Vector3d& dot : BoardObjectPoints(board)) {
      add_curve([&](double t) {
        const double angle = 2.0 * M_PI * t;
        return in_camera(dot.x() + r * std::cos(angle), dot.y() + r * std::sin(angle));
      });
    }
  }

  const double paper_dn = options.foreground_dn, ink_dn = options.background_dn;
  primitive.intersect = [board, paper, rotation, origin, normal, paper_dn,
                         ink_dn](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
    const double denom = normal.dot(ray);
    if (!(denom > 0.0)) return std::nullopt;  // parallel, or towards the back
    const double depth = normal.dot(origin) / denom;
    if (!(depth > 0.0)) return std::nullopt;
    const Eigen::Vector3d p_in_board = rotation.transpose() * (depth * ray - origin);
    if (!paper.Contains(p_in_board.x(), p_in_board.y())) return std::nullopt;
    return RayHit{depth, IsInk(board, p_in_board.x(), p_in_board.y()) ? ink_dn : paper_dn};
  };
  return primitive;
}

cv::Mat RenderBoard(const Camera& camera, const Board& board, const Rigid3& camera_from_board,
                    const RenderOptions& options, std::mt19937_64& rng) {
  options.Check();
  std::vector<ScenePrimitive> primitives;
  std::optional<ScenePrimitive> primitive =
      MakeBoardPrimitive(camera, board, camera_from_board, options);
  if (primitive.has_value()) primitives.push_back(std::move(*primitive));
  return RenderScene(camera, primitives, options, rng);
}

}  // namespace tcpcal
