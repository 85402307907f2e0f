// The baseline PlaceMatchers (issue 5): NetVLAD top-1, LoST-X with and without the layout
// check (lostx.h) and the janus extension seq2single + layout check (lostx.h).
#pragma once

#include "matcher/baselines/lostx.h"
#include "matcher/place_matcher.h"

namespace janus {

// "netvlad_top1": the retrieval's own ranking (score = the global descriptor's cosine
// distance of each candidate), so the decision is the retrieval's top-1.
class NetVladTop1Matcher : public PlaceMatcher {
 public:
  std::string Name() const override { return "netvlad_top1"; }
  std::string ConfigString() const override { return "netvlad_top1"; }
  std::vector<double> Score(int query, const std::vector<int>& candidates) const override;
};

// Registers netvlad_top1, lostx, lostx_no_layout and seq2single+layout with the
// PlaceMatcher registry (idempotent). Call once before CreatePlaceMatcher (janus_main does).
void RegisterBaselinePlaceMatchers();

}  // namespace janus
