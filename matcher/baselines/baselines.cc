#include "matcher/baselines/baselines.h"

#include <limits>
#include <mutex>

#include "core/error.h"
#include "core/options.h"

namespace janus {

// ------------------------------------------------------------------------------- VLAD top-1

std::vector<double> VladTop1Matcher::Score(int query, const std::vector<int>& candidates) const {
  JANUS_CHECK(context_.retrieval);
  const auto& cand = context_.retrieval->candidates[query];
  const auto& dist = context_.retrieval->distances[query];
  std::vector<double> scores(candidates.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < candidates.size(); ++i)
    for (size_t j = 0; j < cand.size(); ++j)
      if (cand[j] == candidates[i]) {
        scores[i] = dist[j];
        break;
      }
  return scores;
}

void RegisterBaselinePlaceMatchers() {
  static std::once_flag once;
  std::call_once(once, [] {
    RegisterPlaceMatcher("vlad_top1", [](YamlMap* map) -> std::unique_ptr<PlaceMatcher> {
      if (map) map->Finish();
      return std::make_unique<VladTop1Matcher>();
    });
    RegisterPlaceMatcherAlias("netvlad_top1", "vlad_top1");
    for (bool layout : {true, false})
      RegisterPlaceMatcher(layout ? "lostx" : "lostx_no_layout",
                           [layout](YamlMap* map) -> std::unique_ptr<PlaceMatcher> {
                             LostXOptions o;
                             o.layout_check = layout;
                             if (map) ReadLostXOptions(*map, &o);
                             o.layout_check = layout;  // The name decides.
                             return std::make_unique<LostXMatcher>(o);
                           });
    RegisterPlaceMatcher("seq2single+layout", [](YamlMap* map) -> std::unique_ptr<PlaceMatcher> {
      Seq2SingleLayoutOptions o;
      if (map) ReadSeq2SingleLayoutOptions(*map, &o);
      return std::make_unique<Seq2SingleLayoutMatcher>(o);
    });
    RegisterSequenceMatcher("seq2single+layout", [](const SequenceCell& cell) -> std::unique_ptr<PlaceMatcher> {
      Seq2SingleLayoutOptions o;
      o.seq2single = Seq2SingleOptionsOf(cell);
      return std::make_unique<Seq2SingleLayoutMatcher>(o);
    });
  });
}

}  // namespace janus
