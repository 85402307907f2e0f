// What a recall means: its chance level, and where matches land relative to the query.
#pragma once

#include <vector>

#include "analysis/ground_truth.h"
#include "analysis/metrics.h"

namespace janus {

// Chance level of recall at radius r: the probability that a reference frame drawn uniformly
// at random is correct for the query at r (GroundTruth::IsCorrect), averaged over all
// queries (a query without a correct frame contributes 0). Without positions the radius is
// ignored (correct lists only). 0 when there are no reference frames.
double ChanceRecallAtRadius(const GroundTruth& gt, int num_reference, double radius_m);

// Signed along-track offset of a query's match: the match's reference position minus the
// query's position, projected on the query's direction of travel (from its neighbouring
// query positions): positive = the match lies ahead of the query. Paper setting: a rear
// reference camera sees what the front query camera sees from about 40 m ahead.
struct MatchOffsetSummary {
  int matched = 0;              // Queries with a match (misses have no offset).
  double median_m = 0;          // Median signed offset (NaN without matches).
  double mean_abs_m = 0;        // Mean absolute offset (NaN without matches).
  double within_ahead_0_56m = 0;  // Fraction of all queries whose match is 0..56 m ahead
                                  // (the covisible window of opposing views).
};
// Needs positions (InputError otherwise).
MatchOffsetSummary MatchOffsets(const std::vector<QueryMatch>& matches, const GroundTruth& gt);

}  // namespace janus
