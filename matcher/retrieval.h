// Top-N retrieval by cosine distance between global descriptors.
#pragma once

#include <vector>

#include "matcher/global_descriptor.h"

namespace janus {

struct RetrievalOptions {
  int top_n = 5;  // Candidates per query.
  void Check() const;
};

// Top-N candidates of every query.
struct Retrieval {
  int top_n = 0;
  std::vector<std::vector<int>> candidates;       // [query][rank] reference frame, best first.
  std::vector<std::vector<float>> distances;      // [query][rank] cosine distance 1 - <q, r>.
};

// For every query row, the top_n reference rows of smallest cosine distance (ties: lower
// reference index first); top_n is clipped to the number of references. InputError when the
// descriptor dimensions differ.
Retrieval RetrieveTopN(const GlobalDescriptors& reference, const GlobalDescriptors& query,
                       const RetrievalOptions& options);

}  // namespace janus
