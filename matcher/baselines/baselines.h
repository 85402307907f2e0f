// The baseline PlaceMatchers: the retrieval's top-1, LoST-X with and without the
// layout check (lostx.h) and the janus extension seq2single + layout check (lostx.h).
#pragma once

#include "matcher/baselines/lostx.h"
#include "matcher/place_matcher.h"

namespace janus {

// "vlad_top1" (old name "netvlad_top1", kept as an alias): the retrieval's own ranking
// (score = the global descriptor's cosine distance of each candidate), so the decision is the
// retrieval's top-1. The descriptor is VLAD over the janus dense features (or imported
// descriptors), not NetVLAD: the paper's NetVLAD baseline only when NetVLAD descriptors are
// imported (imgGlobalDesc/).
class VladTop1Matcher : public PlaceMatcher {
 public:
  std::string Name() const override { return "vlad_top1"; }
  std::string ConfigString() const override { return "vlad_top1"; }
  PlaceMatcherCapabilities Capabilities() const override {
    PlaceMatcherCapabilities c;
    c.summary = "the retrieval's top-1 (VLAD over the dense features, or imported descriptors)";
    c.is_retrieval = true;
    return c;
  }
  std::vector<double> Score(int query, const std::vector<int>& candidates) const override;
};

// Registers vlad_top1 (alias netvlad_top1), lostx, lostx_no_layout and seq2single+layout
// with the PlaceMatcher registry (idempotent). Call once before CreatePlaceMatcher (janus_main does).
void RegisterBaselinePlaceMatchers();

}  // namespace janus
