// What the detection of an image dataset looked like, in a few numbers a cell engineer can act
// on: how crowded the images were, which evidence chose the TCP target, and the target's image
// quality (contrast, edge width as the focus signal, saturation) over the images where it was
// found. calibrate prints it and writes it to --json (docs/cli.md); the per-pose details are in
// ImageDataset itself (CameraDetection).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tcpcal/pipeline/image_dataset.h"

namespace tcpcal {

// The smallest, median and largest of some values; count 0 when there were none.
struct ValueRange {
  int count = 0;
  double min = 0.0;
  double median = 0.0;
  double max = 0.0;
};

struct DetectionSummary {
  int pairs = 0;                     // poses whose two images were read
  int pairs_used = 0;                // of them, the TCP target measured in both
  ValueRange candidates_per_image;   // every blob the detector saw
  ValueRange target_like_per_image;  // passed the detector's image tests (refined or screened)
  // How many poses' TCP target was chosen by each evidence (IdentificationEvidenceName), for
  // the poses where it was found.
  std::map<std::string, int> evidence;
  // The TCP target's quality over the images where it was found.
  ValueRange contrast_dn;
  ValueRange edge_width_px;       // the 10-90 % width of its edge: ~0.8 px sharp
  ValueRange saturated_fraction;  // of its pixels, 0..1
};

DetectionSummary SummariseDetection(const ImageDataset& dataset);

// Two lines for the console: "12 of 12 pairs used; 39-93 candidates per image (median 69), 8-11
// target-like; the target chosen by metric_size 11, normals 1" and "target: contrast 198-231 DN,
// edge width 2.05-2.41 px (focus), saturated 0-0.3 % of its pixels".
std::vector<std::string> DescribeDetection(const DetectionSummary& summary);

}  // namespace tcpcal
