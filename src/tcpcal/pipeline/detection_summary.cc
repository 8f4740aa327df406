#include "tcpcal/pipeline/detection_summary.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

ValueRange RangeOf(std::vector<double> values) {
  ValueRange r;
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return r;
  std::sort(values.begin(), values.end());
  r.count = static_cast<int>(values.size());
  r.min = values.front();
  r.max = values.back();
  const size_t n = values.size();
  r.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return r;
}

// "39-93" (or "39" when both ends print alike) at this many decimals, the values times scale.
std::string Span(const ValueRange& r, int decimals, double scale = 1.0) {
  const std::string lo = FormatFixed(scale * r.min, decimals);
  const std::string hi = FormatFixed(scale * r.max, decimals);
  return lo == hi ? lo : lo + "-" + hi;
}

}  // namespace

DetectionSummary SummariseDetection(const ImageDataset& dataset) {
  DetectionSummary s;
  std::vector<double> candidates, target_like, contrast, width, saturated;
  for (const DatasetPose& p : dataset.poses) {
    if (!p.images_read) continue;
    ++s.pairs;
    if (p.left.found && p.right.found && p.used()) ++s.pairs_used;
    for (const CameraDetection* d : {&p.left, &p.right}) {
      candidates.push_back(d->num_candidates);
      target_like.push_back(d->num_accepted);
      if (!d->found) continue;
      contrast.push_back(d->target.quality.contrast_dn);
      width.push_back(d->target.quality.edge_width_px);
      saturated.push_back(d->target.quality.saturated_fraction);
    }
    if (!p.targets.empty() && p.targets.front().evidence != IdentificationEvidence::kNone) {
      ++s.evidence[IdentificationEvidenceName(p.targets.front().evidence)];
    }
  }
  s.candidates_per_image = RangeOf(candidates);
  s.target_like_per_image = RangeOf(target_like);
  s.contrast_dn = RangeOf(contrast);
  s.edge_width_px = RangeOf(width);
  s.saturated_fraction = RangeOf(saturated);
  return s;
}

std::vector<std::string> DescribeDetection(const DetectionSummary& s) {
  std::vector<std::string> lines;
  if (s.pairs == 0) return lines;
  std::ostringstream a;
  a << s.pairs_used << " of " << s.pairs << " pairs with the TCP target in both images";
  if (s.candidates_per_image.count > 0) {
    const ValueRange& c = s.candidates_per_image;
    a << "; " << Span(c, 0) << (c.max == 1.0 ? " candidate" : " candidates") << " per image";
    if (c.min != c.max) a << " (median " << FormatFixed(c.median, 0) << ")";
    a << ", " << Span(s.target_like_per_image, 0) << " target-like";
  }
  if (!s.evidence.empty()) {
    a << "; the target chosen by";
    bool first = true;
    for (const auto& [name, count] : s.evidence) {
      a << (first ? " " : ", ") << name << " " << count;
      first = false;
    }
  }
  lines.push_back(a.str());
  if (s.contrast_dn.count > 0) {
    std::ostringstream b;
    b << "target: contrast " << Span(s.contrast_dn, 0) << " DN";
    if (s.edge_width_px.count > 0) {
      b << ", edge width " << Span(s.edge_width_px, 2) << " px (focus: ~0.8 px is sharp)";
    }
    b << ", saturated " << Span(s.saturated_fraction, 1, 100.0) << " % of its pixels";
    lines.push_back(b.str());
  }
  return lines;
}

}  // namespace tcpcal
