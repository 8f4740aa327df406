#include "tcpcal/camera/stereo_rig.h"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>
#include <string_view>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"
#include "tcpcal/util/text.h"

namespace tcpcal {
namespace {

// Rounding noise of a printed double is ~1e-16; below this a fit changes nothing worth a note.
constexpr double kNegligibleOrthonormalityError = 1e-12;

std::string FormatNumber(double x) {
  std::ostringstream os;
  os.precision(3);
  os << x;
  return os.str();
}

Camera PaperLeftCamera() {
  Camera c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 2370.725801;
  c.fy = 2372.156414;
  c.cx = 650.453050;
  c.cy = 529.987091;
  c.dist << -0.143073, 0.552133, 0.000064, 0.002567, 0.0;
  return c;
}

Camera PaperRightCamera() {
  Camera c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 2369.462036;
  c.fy = 2371.719548;
  c.cx = 635.957169;
  c.cy = 511.977788;
  c.dist << -0.098341, -0.230219, 0.000775, 0.000736, 0.0;
  return c;
}

StereoRig Paper2015Rig() {
  StereoRig rig;
  rig.name = "paper-2015";
  rig.left = PaperLeftCamera();
  rig.right = PaperRightCamera();
  Eigen::Matrix3d r;
  r << 0.799958, 0.009838, 0.599975,  //
      -0.016505, 0.999848, 0.005611,  //
      -0.599829, -0.014391, 0.799999;
  const Eigen::Vector3d t(-99.297460, 3.343065, 33.998575);
  const double error = OrthonormalityError(r);
  // The paper prints six decimals, so its R is a rounded rotation: project it, do not reject it.
  rig.right_from_left = Rigid3(Eigen::Quaterniond(FitToRotation(r)).normalized(), t);
  rig.notes.push_back(
      "Liu et al. 2015, section 3.1: two BFLY-PGE-13E4M cameras, 1280x1024; k3 = 0 "
      "(the paper gives k1, k2, p1, p2 only)");
  rig.notes.push_back("the paper's R is orthonormal only to " + FormatNumber(error) +
                      " (max |R^T R - I|, six printed decimals); fitted onto SO(3)");
  return rig;
}

// OpenCV 4.6's FileStorage parser passes its arguments to cv::error swapped, so for a parse
// error the description ("rig.yml(7): Missing ':'", with the line) is in e.func and the
// parser's function name in e.err.
std::string CvMessage(const cv::Exception& e) {
  return e.code == cv::Error::StsParseError && !e.func.empty() ? e.func : e.err;
}

// OpenCV 4.6's YAML parser loops for ever on two layouts (found by fuzz_rig_yaml): a top-level
// map that ends before the file does, because its first key is indented or follows "---" on
// the same line and a later line is indented less, or because of a document end "...", when a
// "-" comes after it (the parser skips three characters and never consumes the "-"). A YAML rig
// file (OpenCV reads a file as YAML when it starts with "%YAML") is one document whose
// top-level keys start in the first column, as OpenCV and tcpcal write it: anything else is
// refused before OpenCV reads it.
void CheckRigYamlLayout(std::string_view text, const std::string& file) {
  if (text.substr(0, 5) != "%YAML") return;
  bool in_map = false;
  int line_number = 0;
  for (const std::string_view line : SplitLines(text)) {
    ++line_number;
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string_view::npos || line[first] == '#') continue;
    if (!in_map && line[first] == '%') continue;  // a directive: OpenCV skips the line
    if (line.substr(0, 3) == "...") {
      ThrowInputError(file, line_number, "",
                      "a YAML document end '...': a rig file is one YAML document");
    }
    if (in_map) continue;
    if (line.substr(0, 3) == "---") {
      const std::string_view rest = Trim(line.substr(3));
      if (!rest.empty() && rest[0] != '#') {
        ThrowInputError(file, line_number, "",
                        "the first key must be on the line after '---', in the first column");
      }
      continue;
    }
    if (first != 0) {
      ThrowInputError(file, line_number, "",
                      "the top-level keys must start in the first column (M1: ..., not '  M1: "
                      "...')");
    }
    in_map = true;
  }
}

// A rig file is text: a control character (a NUL above all) is refused before OpenCV reads it,
// since OpenCV 4.6's YAML parser loops for ever on a NUL inside a line (found by fuzz_rig_yaml),
// and no YAML, XML or JSON rig holds one.
void CheckRigText(std::string_view text, const std::string& file) {
  int line_number = 1;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte == '\n') ++line_number;
    if (byte >= 0x20 || byte == '\n' || byte == '\r' || byte == '\t') continue;
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02x", byte);
    ThrowInputError(file, line_number, "",
                    std::string("a control character (byte ") + hex + "): a rig file is text");
  }
}

// One opened FileStorage and its file name, for reading keys with messages that name both.
class RigFile {
 public:
  explicit RigFile(const std::filesystem::path& path) : name_(path.string()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw InputError(name_ + ": cannot open for reading (no such file)");
    }
    const std::string text = ReadFileToString(path);
    CheckRigText(text, name_);
    CheckRigYamlLayout(text, name_);
    try {
      if (!fs_.open(name_, cv::FileStorage::READ)) {
        throw InputError(name_ + ": cannot open as an OpenCV FileStorage file (YAML/XML/JSON)");
      }
    } catch (const cv::Exception& e) {
      throw InputError(name_ + ": malformed file: " + CvMessage(e));
    } catch (const std::exception& e) {
      // OpenCV 4.6's YAML parser lets a std::length_error out for an empty key in a nested map
      // ("   : x"), where it reports a cv::Exception for the same key at the top level.
      throw InputError(name_ + ": malformed file: OpenCV's reader failed (" + e.what() + ")");
    }
    // FileStorage's operator[] asserts that the top level is a map (a cv::Exception from every
    // key looked up), so a file whose top level is a list or a value is refused here, once.
    const cv::FileNode root = fs_.root();
    if (!root.isMap() && !root.isNone()) {
      throw InputError(name_ + ": expected keys (M1, D1, ...) at the top level, not a " +
                       (root.isSeq() ? "list" : "single value"));
    }
  }

  const std::string& name() const { return name_; }
  bool Has(const std::string& key) const { return !Node(key).empty() && !Node(key).isNone(); }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    ThrowInputError(name_, 0, key, what);
  }

  // A matrix stored as !!opencv-matrix, or a plain sequence of numbers (read as a column).
  Eigen::MatrixXd Matrix(const std::string& key) const {
    if (!Has(key)) Fail(key, "missing");
    const cv::FileNode node = Node(key);
    cv::Mat mat;
    if (node.isSeq()) {
      mat = cv::Mat(static_cast<int>(node.size()), 1, CV_64F);
      int i = 0;
      for (const cv::FileNode& element : node) {
        if (!element.isReal() && !element.isInt()) Fail(key, "sequence entry is not a number");
        mat.at<double>(i++, 0) = static_cast<double>(element);
      }
    } else {
      CheckMatrixHeader(key, node);
      try {
        node >> mat;
      } catch (const cv::Exception& e) {
        Fail(key, "not a matrix: " + CvMessage(e));
      }
    }
    if (mat.empty() || mat.channels() != 1) Fail(key, "not a matrix");
    mat.convertTo(mat, CV_64F);
    Eigen::MatrixXd out(mat.rows, mat.cols);
    for (int r = 0; r < mat.rows; ++r)
      for (int c = 0; c < mat.cols; ++c) out(r, c) = mat.at<double>(r, c);
    if (!out.allFinite()) Fail(key, "has a non-finite entry");
    return out;
  }

  Eigen::MatrixXd MatrixOfSize(const std::string& key, int rows, int cols) const {
    const Eigen::MatrixXd m = Matrix(key);
    if (m.rows() != rows || m.cols() != cols) {
      Fail(key, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
                    " matrix, got " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
    }
    return m;
  }

  // A 3-vector stored as 3x1 or 1x3.
  Eigen::Vector3d Vector3(const std::string& key) const {
    const Eigen::MatrixXd m = Matrix(key);
    if (m.size() != 3 || (m.rows() != 1 && m.cols() != 1)) {
      Fail(key, "expected a 3x1 vector, got " + std::to_string(m.rows()) + "x" +
                    std::to_string(m.cols()));
    }
    return Eigen::Map<const Eigen::Vector3d>(m.data());
  }

  int PositiveInt(const std::string& key) const {
    const cv::FileNode node = Node(key);
    if (!node.isInt() && !node.isReal()) Fail(key, "not a number");
    return CheckedSize(key, static_cast<double>(node));
  }

  // Image size from image_width + image_height, or imageSize / image_size = [w, h]; nullopt
  // when none of them is present.
  std::optional<std::pair<int, int>> ImageSize() const {
    if (Has("image_width") || Has("image_height")) {
      if (!Has("image_width")) Fail("image_width", "missing (image_height is given)");
      if (!Has("image_height")) Fail("image_height", "missing (image_width is given)");
      return std::make_pair(PositiveInt("image_width"), PositiveInt("image_height"));
    }
    for (const char* key : {"imageSize", "image_size"}) {
      if (!Has(key)) continue;
      const Eigen::MatrixXd m = Matrix(key);
      if (m.size() != 2) Fail(key, "expected [width, height]");
      return std::make_pair(CheckedSize(key, m(0)), CheckedSize(key, m(1)));
    }
    return std::nullopt;
  }

 private:
  cv::FileNode Node(const std::string& key) const { return fs_[key]; }

  // OpenCV reads an !!opencv-matrix's rows and cols without checking them (a string such as
  // "(3" reads as INT_MAX) and allocates rows x cols before it looks at the data, so a corrupt
  // header would ask for gigabytes: rows and cols must be positive whole numbers whose product
  // is the number of data entries (one channel; the data is in the file, so its size is bounded).
  void CheckMatrixHeader(const std::string& key, const cv::FileNode& node) const {
    if (!node.isMap()) Fail(key, "not a matrix (expected !!opencv-matrix or a list of numbers)");
    for (const char* field : {"rows", "cols"}) {
      const cv::FileNode n = node[field];
      if (!n.isInt() || static_cast<int>(n) < 1) {
        Fail(key, std::string("not a matrix: ") + field + " is not a positive whole number");
      }
    }
    const cv::FileNode data = node["data"];
    if (!data.isSeq()) Fail(key, "not a matrix: no data list");
    const std::size_t rows = static_cast<std::size_t>(static_cast<int>(node["rows"]));
    const std::size_t cols = static_cast<std::size_t>(static_cast<int>(node["cols"]));
    if (data.size() != rows * cols) {
      Fail(key, "not a matrix: data holds " + std::to_string(data.size()) +
                    " numbers, rows x cols = " + std::to_string(rows) + "x" + std::to_string(cols) +
                    " needs " + std::to_string(rows * cols));
    }
  }

  int CheckedSize(const std::string& key, double value) const {
    if (!(value >= 1.0 && value == std::floor(value))) {
      Fail(key, "not a positive whole number of pixels: " + FormatNumber(value));
    }
    if (value > kMaxInputImageSide_px) {
      Fail(key, FormatNumber(value) + " px is beyond " + std::to_string(kMaxInputImageSide_px) +
                    " px: no camera has so large an image (one frame would be " +
                    FormatNumber(value * value / (1 << 20)) + " MiB)");
    }
    return static_cast<int>(value);
  }

  std::string name_;
  cv::FileStorage fs_;
};

// OpenCV's distortion vector lengths: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]].
Eigen::Matrix<double, 5, 1> ReadDistortion(const RigFile& file, const std::string& key) {
  const Eigen::MatrixXd d = file.Matrix(key);
  const Eigen::Index n = d.size();
  if ((d.rows() != 1 && d.cols() != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
    file.Fail(key, "expected a distortion vector of 4, 5, 8, 12 or 14 entries, got " +
                       std::to_string(d.rows()) + "x" + std::to_string(d.cols()));
  }
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(d.data(), n);
  static const char* const kHigherTerms[] = {"k4", "k5", "k6", "s1", "s2", "s3", "s4", "tx", "ty"};
  for (Eigen::Index i = 5; i < n; ++i) {
    if (v[i] != 0.0) {
      file.Fail(key, std::string("entry ") + std::to_string(i) + " (" + kHigherTerms[i - 5] +
                         ") = " + FormatNumber(v[i]) +
                         ": the rational, thin-prism and tilted models are not supported, only "
                         "k1, k2, p1, p2, k3");
    }
  }
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(n, 5); ++i) {
    if (!(std::abs(v[i]) <= kMaxInputDistortion)) {
      file.Fail(key, "entry " + std::to_string(i) + " = " + FormatNumber(v[i]) + " is beyond +-" +
                         FormatNumber(kMaxInputDistortion) +
                         ": no lens has so large a distortion coefficient");
    }
  }
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();
  dist.head(std::min<Eigen::Index>(n, 5)) = v.head(std::min<Eigen::Index>(n, 5));
  return dist;
}

Camera ReadCamera(const RigFile& file, const std::string& m_key, const std::string& d_key) {
  const Eigen::MatrixXd m = file.MatrixOfSize(m_key, 3, 3);
  if (m(0, 1) != 0.0) {
    file.Fail(m_key, "skew " + FormatNumber(m(0, 1)) + " is not supported (the model has none)");
  }
  if (m(1, 0) != 0.0 || m(2, 0) != 0.0 || m(2, 1) != 0.0 || m(2, 2) != 1.0) {
    file.Fail(m_key, "not a camera matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (!(m(0, 0) > 0.0 && m(1, 1) > 0.0)) {
    file.Fail(m_key, "focal lengths must be positive, got fx=" + FormatNumber(m(0, 0)) +
                         " fy=" + FormatNumber(m(1, 1)));
  }
  if (!(m(0, 0) <= kMaxInputFocal_px && m(1, 1) <= kMaxInputFocal_px)) {
    file.Fail(m_key, "focal length fx=" + FormatNumber(m(0, 0)) + " fy=" + FormatNumber(m(1, 1)) +
                         " px is beyond " + FormatNumber(kMaxInputFocal_px) +
                         " px: no lens and sensor give so narrow a view");
  }
  if (!(std::abs(m(0, 2)) <= kMaxInputPixel_px && std::abs(m(1, 2)) <= kMaxInputPixel_px)) {
    file.Fail(m_key, "principal point cx=" + FormatNumber(m(0, 2)) +
                         " cy=" + FormatNumber(m(1, 2)) + " px is beyond +-" +
                         FormatNumber(kMaxInputPixel_px) + " px: far outside any image");
  }
  Camera camera;
  camera.fx = m(0, 0);
  camera.fy = m(1, 1);
  camera.cx = m(0, 2);
  camera.cy = m(1, 2);
  camera.dist = ReadDistortion(file, d_key);
  return camera;
}

Rigid3 ReadRightFromLeft(const RigFile& file, std::vector<std::string>& notes) {
  const Eigen::Matrix3d r = file.MatrixOfSize("R", 3, 3);
  const Eigen::Vector3d t = file.Vector3("T");
  static_assert(kMaxInputPosition_mm == 1e5, "the message below says 100000 mm");
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(t[i]) <= kMaxInputPosition_mm)) {
      file.Fail("T", "entry " + std::to_string(i) + " = " + FormatNumber(t[i]) +
                         " mm is beyond +-100000 mm: no stereo baseline is 100 m (T is in mm)");
    }
  }
  const StatusOr<Rigid3> right_from_left = Rigid3::FromRotationMatrix(r, t);
  if (!right_from_left.ok())
    file.Fail("R", "not a rotation: " + right_from_left.status().message());
  const double error = OrthonormalityError(r);
  if (error > kNegligibleOrthonormalityError) {
    notes.push_back(file.name() + ": R was orthonormal only to " + FormatNumber(error) +
                    " (max |R^T R - I|); fitted onto SO(3)");
  }
  return *right_from_left;
}

void SetImageSize(const std::optional<std::pair<int, int>>& size, const std::string& source,
                  StereoRig& rig) {
  if (size.has_value()) {
    rig.left.width = rig.right.width = size->first;
    rig.left.height = rig.right.height = size->second;
  } else {
    rig.notes.push_back(source +
                        ": no image size (image_width/image_height, imageSize or image_size); "
                        "it will come from the images");
  }
}

cv::Mat ToCvMat(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

}  // namespace

StatusOr<StereoRig> StereoRigPreset(const std::string& name) {
  if (name == "paper-2015") return Paper2015Rig();
  std::string known;
  for (const std::string& n : StereoRigPresetNames()) known += (known.empty() ? "" : ", ") + n;
  return NotFound("no stereo rig preset named '" + name + "' (known: " + known + ")");
}

std::vector<std::string> StereoRigPresetNames() { return {"paper-2015"}; }

StereoRig LoadStereoRig(const std::filesystem::path& path) {
  const RigFile file(path);
  StereoRig rig;
  rig.name = file.name();
  rig.left = ReadCamera(file, "M1", "D1");
  rig.right = ReadCamera(file, "M2", "D2");
  rig.right_from_left = ReadRightFromLeft(file, rig.notes);
  SetImageSize(file.ImageSize(), file.name(), rig);
  return rig;
}

StereoRig LoadStereoRig(const std::filesystem::path& intrinsics_path,
                        const std::filesystem::path& extrinsics_path) {
  const RigFile intrinsics(intrinsics_path);
  const RigFile extrinsics(extrinsics_path);
  StereoRig rig;
  rig.name = intrinsics.name() + " + " + extrinsics.name();
  rig.left = ReadCamera(intrinsics, "M1", "D1");
  rig.right = ReadCamera(intrinsics, "M2", "D2");
  rig.right_from_left = ReadRightFromLeft(extrinsics, rig.notes);
  std::optional<std::pair<int, int>> size = intrinsics.ImageSize();
  if (!size.has_value()) size = extrinsics.ImageSize();
  SetImageSize(size, rig.name, rig);
  return rig;
}

void SaveStereoRig(const StereoRig& rig, const std::filesystem::path& path) {
  TCPCAL_CHECK_MSG(rig.left.width == rig.right.width && rig.left.height == rig.right.height,
                   "the one-file rig format has one image size for both cameras");
  std::string extension = path.extension().string();
  if (extension != ".xml" && extension != ".json") extension = ".yml";
  std::string contents;
  try {
    // MEMORY: the whole file is built as a string first, then written atomically.
    cv::FileStorage fs(extension, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    if (extension == ".yml") {
      fs.writeComment(
          "tcpcal stereo rig: right_from_left is x_right = R * x_left + T, T in mm; "
          "D = k1 k2 p1 p2 k3");
    }
    if (rig.left.HasImageSize()) {
      fs << "image_width" << rig.left.width << "image_height" << rig.left.height;
    }
    fs << "M1" << ToCvMat(rig.left.K()) << "D1" << ToCvMat(rig.left.dist.transpose());
    fs << "M2" << ToCvMat(rig.right.K()) << "D2" << ToCvMat(rig.right.dist.transpose());
    fs << "R" << ToCvMat(rig.right_from_left.RotationMatrix()) << "T"
       << ToCvMat(rig.right_from_left.translation);
    contents = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot format the rig: " + CvMessage(e));
  }
  WriteFileAtomically(path, contents);
}

}  // namespace tcpcal
