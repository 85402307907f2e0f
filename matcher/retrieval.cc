#include "matcher/retrieval.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "matcher/parallel.h"

namespace janus {

void RetrievalOptions::Check() const {
  JANUS_CHECK_OPTION(RetrievalOptions, top_n, top_n >= 1);
}

Retrieval RetrieveTopN(const GlobalDescriptors& ref, const GlobalDescriptors& query,
                       const RetrievalOptions& options) {
  options.Check();
  if (ref.rows.rows() == 0) JANUS_INPUT_ERROR(ref.source << ": no reference descriptors");
  if (ref.rows.cols() != query.rows.cols())
    JANUS_INPUT_ERROR(query.source << ": global descriptors have " << query.rows.cols()
                                   << " dimensions, the reference (" << ref.source << ") "
                                   << ref.rows.cols());
  const int nq = static_cast<int>(query.rows.rows()), nr = static_cast<int>(ref.rows.rows());
  const int n = std::min(options.top_n, nr);
  Retrieval out;
  out.top_n = n;
  out.candidates.resize(nq);
  out.distances.resize(nq);
  ParallelFor(nq, 0, [&](long q) {
    std::vector<float> dist(nr);
    for (int r = 0; r < nr; ++r) dist[r] = 1.f - query.rows.row(q).dot(ref.rows.row(r));
    std::vector<int> idx(nr);
    std::iota(idx.begin(), idx.end(), 0);
    std::partial_sort(idx.begin(), idx.begin() + n, idx.end(), [&](int a, int b) {
      return dist[a] < dist[b] || (dist[a] == dist[b] && a < b);
    });
    for (int i = 0; i < n; ++i) {
      out.candidates[q].push_back(idx[i]);
      out.distances[q].push_back(dist[idx[i]]);
    }
  });
  return out;
}

}  // namespace janus
