// Sequence-to-single matching (Garg, Suenderhauf, Milford, ICRA 2019 "Look No Deeper",
// sections III-C and III-D).
//
// For query q and candidate r the reference sequence is r + s * j for
// j in [-floor(l/2), ceil(l/2)) (l frames spaced by the frame skip s; the anchor `start`
// takes j in [0, l), `end` j in (-l, 0]), clipped to the traverse. Reference keypoints are
// kept where 0 < depth < d. For every channel k the distance is the minimum cosine distance between the query's keypoint k and the kept
// keypoints k of the sequence; the candidate's score is the mean over channels with at
// least one kept keypoint (+inf when none). Lowest score wins; a query all of whose
// candidates score +inf is a miss. l = 1 is the single-image variant.
//
// The sweep form (docs/architecture.md "the one idea"): every (d, l, s, depth source) cell
// is a function of dist[q][f][k] (query keypoint k vs reference frame f's keypoint k, for
// every f in the widest window of any of q's candidates) and depth[f][k]. ComputeDistances
// builds dist once; EvaluateGrid evaluates a whole d x l x s grid from it, incrementally in l.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "matcher/global_descriptor.h"
#include "matcher/place_matcher.h"

namespace janus {

// Bounds of the sequence axes (a configuration asking for more is refused): windows of
// up to 10 000 frames at skips of up to 10 000 frames keep every offset within int.
inline constexpr int kMaxSeqLen = 10000;
inline constexpr int kMaxFrameSkip = 10000;

struct Seq2SingleOptions {
  double depth_threshold_m = 20;  // d: keep reference keypoints with 0 < depth < d (inf = no filter).
  int seq_len = 12;               // l: reference frames per sequence (1 = single image).
  int frame_skip = 1;             // s: spacing of the sequence's reference frames (1, 2, 4, ...).
  SequenceAnchor sequence_anchor = SequenceAnchor::kCentre;  // Where the candidate sits in it.
  int threads = 0;                // Worker threads (0 = all cores); results do not depend on it.
  // g of SetGlobalTerm (0 = the paper's score); needs the retrieval's descriptors in the
  // MatchContext.
  double global_weight = 0;
  void Check() const;
  std::string ConfigString() const;
};

// The options of one grid cell (d, l, s, anchor, threads), for the sequence matchers' cell factories.
Seq2SingleOptions Seq2SingleOptionsOf(const SequenceCell& cell);

// Offsets j * s of the anchor's window (centre: j in [-floor(l/2), ceil(l/2)); start:
// [0, l); end: (-l, 0]), in increasing j order.
std::vector<int> SequenceOffsets(int seq_len, int frame_skip,
                                 SequenceAnchor anchor = SequenceAnchor::kCentre);
// The offset j * s that a window of length l - 1 lacks to be the one of length l (l >= 1):
// the order EvaluateGrid adds frames in.
int SequenceOffsetAdded(int seq_len, int frame_skip, SequenceAnchor anchor);

// dist[f][k] of one query for the union of its candidates' widest windows.
struct QueryDistances {
  int query = 0;
  int channels = 0;
  std::vector<int> candidates;   // Top-N reference frames, retrieval order.
  std::vector<int> frames;       // Sorted unique reference frames of the widest windows.
  std::vector<float> dist;       // [frames.size() x channels] cosine distances.
  // [frames.size()] added to every keypoint distance of that frame before the minimum over
  // the sequence (SetGlobalTerm: the seq2single global weight); empty = nothing added.
  std::vector<float> frame_offset;
  // Row of reference frame f in `dist`, or -1 if f is not in `frames`.
  int RowOf(int frame) const;
};

// The windows to precompute: all offsets of every (l <= max_seq_len, s in frame_skips).
struct WindowSpec {
  int max_seq_len = 12;
  std::vector<int> frame_skips = {1};
  SequenceAnchor anchor = SequenceAnchor::kCentre;
};

// dist of query q against every frame in the union of its candidates' windows.
// With a finite `only_below_depth_m` and reference depths, distances of reference keypoints
// that fail 0 < depth < only_below_depth_m are skipped (set to 1, never read by a cell with
// that threshold): the single-cell fast path. The sweep form passes nothing (every d).
QueryDistances ComputeDistances(const MatchTraverse& reference, const MatchTraverse& query,
                                int q, const std::vector<int>& candidates,
                                const WindowSpec& windows,
                                double only_below_depth_m = std::numeric_limits<double>::infinity());

// The global term of seq2single (janus's extension of the paper's score; weight 0 is the
// paper's): with g > 0, every keypoint distance of reference frame f becomes
// dist + g (1 - <query, f>) over the two images' L2-normalised retrieval descriptors, so that
// a sequence's frames that also look alike as wholes are preferred, keypoint by keypoint.
// Sets qd->frame_offset (cleared for g = 0). InputError when the descriptors' dimensions
// differ or a frame lies outside them; g must be finite and in [0, kMaxGlobalWeight].
inline constexpr double kMaxGlobalWeight = 1000;
// InputError (OptionViolation of `owner`, key global_weight) unless g is finite and in
// [0, kMaxGlobalWeight].
void CheckGlobalWeight(const char* owner, double g);
void SetGlobalTerm(const GlobalDescriptors& reference, const GlobalDescriptors& query, double g,
                   QueryDistances* qd);

// Per-frame per-channel keypoint depths of the reference for one depth source:
// depth[f * channels + k] (metres, 0 = no return). Empty = no depth filter.
using KeypointDepthTable = std::vector<float>;
KeypointDepthTable FlattenDepths(const MatchTraverse& reference);

// Score of candidate `candidate` from precomputed distances (s, l must lie within the
// WindowSpec used for `qd`; +inf when no keypoint is kept).
double ScoreCandidate(const QueryDistances& qd, int candidate, const KeypointDepthTable& depth,
                      int num_reference_frames, double depth_threshold_m, int seq_len,
                      int frame_skip, SequenceAnchor anchor = SequenceAnchor::kCentre);

// A characterisation grid of one depth source.
struct GridSpec {
  std::vector<double> depth_thresholds_m;  // d values.
  std::vector<int> seq_lens;               // l values (any order).
  std::vector<int> frame_skips;            // s values.
  SequenceAnchor anchor = SequenceAnchor::kCentre;  // One anchor for the whole grid.
  void Check() const;
};

// result[((i_d * L) + i_l) * S + i_s] = decision of every query for that cell.
struct GridResult {
  GridSpec spec;
  std::vector<std::vector<MatchResult>> cells;
  const std::vector<MatchResult>& At(int i_d, int i_l, int i_s) const {
    return cells[(static_cast<size_t>(i_d) * spec.seq_lens.size() + i_l) *
                     spec.frame_skips.size() + i_s];
  }
};

// Evaluates every cell of `grid` for every query from precomputed distances (threads: 0 =
// all cores). Cost ~ |d| * |s| * N * max(l) * C per query, independent of |l|.
GridResult EvaluateGrid(const std::vector<QueryDistances>& distances,
                        const KeypointDepthTable& depth, int num_reference_frames,
                        const GridSpec& grid, int threads = 0);

// The PlaceMatcher backend "seq2single".
class Seq2SingleMatcher : public PlaceMatcher {
 public:
  explicit Seq2SingleMatcher(const Seq2SingleOptions& options);
  std::string Name() const override { return "seq2single"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  PlaceMatcherCapabilities Capabilities() const override {
    return {"sequence-to-single (Garg et al. 2019): mean per-channel minimum keypoint distance "
            "over the reference sequence",
            /*needs_labels=*/false, /*uses_depth=*/true, /*uses_sequence=*/true};
  }
  void Prepare(const MatchContext& context) override;
  std::vector<double> Score(int query, const std::vector<int>& candidates) const override;
  const Seq2SingleOptions& options() const { return options_; }

 private:
  Seq2SingleOptions options_;
  KeypointDepthTable depth_;
};

// Reads Seq2SingleOptions from YAML keys depth_threshold_m, seq_len, frame_skip,
// sequence_anchor, threads (the spelling of a sweep YAML; results name them d, l and skip,
// the paper's symbols, and anchor).
void ReadSeq2SingleOptions(YamlMap& map, Seq2SingleOptions* options);
// Reads `key` (absent: *anchor unchanged); any name but centre, start, end fails naming
// the file, line and key.
void GetSequenceAnchor(YamlMap& map, const std::string& key, SequenceAnchor* anchor);

}  // namespace janus
