#include "analysis/chance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace janus {

double ChanceRecallAtRadius(const GroundTruth& gt, int num_reference, double radius_m) {
  if (num_reference <= 0 || gt.num_queries() == 0) return 0;
  double sum = 0;
  for (int q = 0; q < gt.num_queries(); ++q) {
    int correct = 0;
    for (int f = 0; f < num_reference; ++f) correct += gt.IsCorrect(q, f, radius_m);
    sum += static_cast<double>(correct) / num_reference;
  }
  return sum / gt.num_queries();
}

MatchOffsetSummary MatchOffsets(const std::vector<QueryMatch>& matches, const GroundTruth& gt) {
  if (!gt.has_positions()) JANUS_INPUT_ERROR("match offsets need positions (ground truth " << gt.source << ")");
  MatchOffsetSummary s;
  std::vector<double> offsets;
  const int nq = static_cast<int>(gt.query_positions.size());
  const int nr = static_cast<int>(gt.reference_positions.size());
  int ahead = 0;
  for (const QueryMatch& m : matches) {
    if (m.match < 0 || m.match >= nr || m.query < 0 || m.query >= nq) continue;
    const Eigen::Vector2d q = gt.query_positions[m.query];
    Eigen::Vector2d dir = gt.query_positions[std::min(nq - 1, m.query + 1)] -
                          gt.query_positions[std::max(0, m.query - 1)];
    if (dir.norm() < 1e-9) dir = Eigen::Vector2d::UnitX();
    const double offset = (gt.reference_positions[m.match] - q).dot(dir.normalized());
    offsets.push_back(offset);
    ahead += offset >= 0 && offset <= 56;
  }
  s.matched = static_cast<int>(offsets.size());
  s.within_ahead_0_56m = matches.empty() ? 0.0 : static_cast<double>(ahead) / matches.size();
  if (offsets.empty()) {
    s.median_m = s.mean_abs_m = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  std::vector<double> sorted = offsets;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  s.median_m = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  double abs_sum = 0;
  for (double o : offsets) abs_sum += std::abs(o);
  s.mean_abs_m = abs_sum / n;
  return s;
}

}  // namespace janus
