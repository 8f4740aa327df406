#include "tcpcal/rig/stereo_board_views.h"

#include <algorithm>
#include <map>
#include <optional>

#include "tcpcal/util/check.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// The last run of digits in the file stem ("left07" -> "07" -> 7), if any.
std::optional<long> FrameNumber(const fs::path& path) {
  const std::string stem = path.stem().string();
  const auto last_digit = std::find_if(stem.rbegin(), stem.rend(), ::isdigit);
  if (last_digit == stem.rend()) return std::nullopt;
  auto first_digit = last_digit;
  while (first_digit != stem.rend() && ::isdigit(*first_digit)) ++first_digit;
  const std::string digits(first_digit.base(), last_digit.base());
  // Longer runs than a long holds are not frame numbers.
  if (digits.size() > 15) return std::nullopt;
  return std::stol(digits);
}

// Pairs by a key; files whose key is missing or taken twice stay unpaired, with a message.
template <typename KeyFn>
void PairByKey(const std::vector<fs::path>& left, const std::vector<fs::path>& right,
               const std::string& key_name, KeyFn key_of, StereoImagePairing* pairing) {
  using Key = typename std::invoke_result_t<KeyFn, const fs::path&>::value_type;
  std::map<Key, std::vector<fs::path>> right_by_key;
  for (const fs::path& path : right) {
    const auto key = key_of(path);
    if (key) {
      right_by_key[*key].push_back(path);
    } else {
      pairing->messages.push_back(path.string() + ": right image has no " + key_name + "; skipped");
    }
  }
  std::map<Key, int> left_count;
  for (const fs::path& path : left) {
    const auto key = key_of(path);
    if (key) ++left_count[*key];
  }
  for (const fs::path& path : left) {
    const auto key = key_of(path);
    if (!key) {
      pairing->messages.push_back(path.string() + ": left image has no " + key_name + "; skipped");
      continue;
    }
    const auto it = right_by_key.find(*key);
    if (it == right_by_key.end()) {
      pairing->messages.push_back(path.string() + ": no right image with the same " + key_name +
                                  "; skipped");
    } else if (it->second.size() != 1 || left_count[*key] != 1) {
      pairing->messages.push_back(path.string() + ": " + key_name +
                                  " shared by several images; skipped");
    } else {
      pairing->pairs.push_back({path, it->second.front()});
    }
  }
  for (const auto& [key, paths] : right_by_key) {
    if (left_count.count(key) == 0) {
      for (const fs::path& path : paths) {
        pairing->messages.push_back(path.string() + ": no left image with the same " + key_name +
                                    "; skipped");
      }
    }
  }
}

std::string ViewName(const StereoImagePair& pair) {
  return pair.left.filename().string() + "|" + pair.right.filename().string();
}

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

}  // namespace

StereoBoardView MakeStereoBoardView(std::string name, std::vector<Eigen::Vector2d> left_px,
                                    std::vector<Eigen::Vector2d> right_px, const BoardSpec& board) {
  TCPCAL_CHECK(!left_px.empty() && left_px.size() == right_px.size());
  const Eigen::Vector2d left_direction = left_px.back() - left_px.front();
  const Eigen::Vector2d right_direction = right_px.back() - right_px.front();
  if (board.type != BoardSpec::Type::kAsymmetricCircles &&
      left_direction.dot(right_direction) < 0.0) {
    std::reverse(right_px.begin(), right_px.end());
  }
  return {std::move(name), std::move(left_px), std::move(right_px)};
}

StereoImagePairing PairStereoImages(std::vector<fs::path> left, std::vector<fs::path> right) {
  std::sort(left.begin(), left.end());
  std::sort(right.begin(), right.end());
  StereoImagePairing pairing;
  if (left.size() == right.size()) {
    for (size_t i = 0; i < left.size(); ++i) pairing.pairs.push_back({left[i], right[i]});
    return pairing;
  }
  std::vector<std::string> right_names;
  for (const fs::path& path : right) right_names.push_back(path.filename().string());
  const bool share_names = std::any_of(left.begin(), left.end(), [&](const fs::path& path) {
    return std::find(right_names.begin(), right_names.end(), path.filename().string()) !=
           right_names.end();
  });
  pairing.messages.push_back("left/right count mismatch: " + std::to_string(left.size()) +
                             " left and " + std::to_string(right.size()) +
                             " right images; pairing by " +
                             (share_names ? "identical file name" : "frame number"));
  if (share_names) {
    PairByKey(
        left, right, "file name",
        [](const fs::path& path) { return std::optional<std::string>(path.filename().string()); },
        &pairing);
  } else {
    PairByKey(left, right, "frame number", FrameNumber, &pairing);
  }
  return pairing;
}

StereoBoardDetections DetectStereoBoards(const std::vector<StereoImagePair>& pairs,
                                         const BoardSpec& board,
                                         const BoardDetectionOptions& options) {
  StereoBoardDetections detections;
  for (const StereoImagePair& pair : pairs) {
    std::vector<Eigen::Vector2d> points[2];
    bool usable = true;
    // Both images are always examined, so that every bad file of a pair is named.
    for (int camera = 0; camera < 2; ++camera) {
      const fs::path& path = camera == 0 ? pair.left : pair.right;
      cv::Size& size = camera == 0 ? detections.left_size : detections.right_size;
      cv::Mat image;
      try {
        image = ReadImage(path, ImageDepth::kEightBit);
      } catch (const ImageFileError& e) {
        detections.messages.push_back(path.string() + ": unreadable image (" + e.problem() +
                                      "); pair skipped");
        usable = false;
        continue;
      }
      if (size.empty()) {
        size = image.size();
      } else if (image.size() != size) {
        detections.messages.push_back(path.string() + ": image is " + SizeText(image.size()) +
                                      ", the first " + (camera == 0 ? "left" : "right") +
                                      " image " + SizeText(size) + "; pair skipped");
        usable = false;
        continue;
      }
      StatusOr<std::vector<Eigen::Vector2d>> found = DetectBoard(image, board, options);
      if (!found.ok()) {
        detections.messages.push_back(path.string() + ": " + found.status().message() +
                                      "; pair skipped");
        usable = false;
        continue;
      }
      points[camera] = std::move(found).value();
    }
    if (!usable) continue;
    detections.views.push_back(
        MakeStereoBoardView(ViewName(pair), std::move(points[0]), std::move(points[1]), board));
  }
  return detections;
}

}  // namespace tcpcal
