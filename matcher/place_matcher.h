// PlaceMatcher: (query, top-N candidates) -> one score per candidate; lowest wins.
//
// Backends register by name (RegisterPlaceMatcher) and are created from a name plus an
// optional YAML map of their options (CreatePlaceMatcher). Built in: "seq2single"
// (matcher/seq2single.h); the baselines (vlad_top1, lostx, ...) register in
// matcher/baselines (RegisterBaselinePlaceMatchers; static registration does not survive
// static linking). Each matcher describes what it needs (Capabilities), so callers check
// the data before doing any work.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "matcher/dense_tensor.h"
#include "matcher/keypoints.h"
#include "matcher/retrieval.h"

namespace janus {

class Dataset;
class YamlMap;

// One traverse as the matchers see it. Frames are 0-based and contiguous.
struct MatchTraverse {
  std::string name;                           // For messages ("dataset:traverse/camera" or a folder).
  std::vector<TensorView> tensors;            // [frame] dense tensor (e.g. a mapped FeatureStore).
  std::vector<FrameKeypoints> keypoints;      // [frame] per-channel keypoints, computed once.
  // [frame][k] depth (metres, 0 = no return) of keypoint k; empty when the traverse has no
  // depth (then no depth filter applies).
  std::vector<std::vector<float>> keypoint_depth_m;
  // Optional provenance for backends that need more (labels, poses); may be null.
  const Dataset* dataset = nullptr;
  std::string traverse;                       // Dataset traverse ("" for imported folders).
  std::string camera;                         // Dataset camera.

  int num_frames() const { return static_cast<int>(tensors.size()); }
  bool has_depth() const { return !keypoint_depth_m.empty(); }
};

// Computes keypoints of every tensor (threads: 0 = all cores); deterministic.
void ComputeAllKeypoints(MatchTraverse* traverse, int threads = 0);
// Checks that every tensor of both traverses has the same grid and channel count and that
// keypoint depths (if any) have one entry per frame and channel: InputError otherwise.
void CheckCompatible(const MatchTraverse& reference, const MatchTraverse& query);

struct MatchContext {
  const MatchTraverse* reference = nullptr;  // Non-owning.
  const MatchTraverse* query = nullptr;      // Non-owning.
  const Retrieval* retrieval = nullptr;      // Top-N candidates per query (non-owning).
  // The descriptors the retrieval ranked with (non-owning; null when not at hand): what
  // seq2single's global term (Seq2SingleOptions::global_weight) compares.
  const GlobalDescriptors* reference_global = nullptr;
  const GlobalDescriptors* query_global = nullptr;
};

// What a matcher needs from the data and what it uses: checked before any feature is
// extracted (CheckCapabilities) and listed by `janus match --help` (PlaceMatcherHelp).
struct PlaceMatcherCapabilities {
  std::string summary;          // One line: what the score is.
  bool needs_labels = false;    // Needs label maps (labels/) of both traverses.
  bool uses_depth = false;      // Filters by reference depth when there is some (none: no filter).
  bool uses_sequence = false;   // Scores a sequence of reference frames around each candidate.
  // Its ranking is the retrieval's own (the candidates in retrieval order), so the
  // retrieval's recall@N is reported with its rows and its label names the retrieval.
  bool is_retrieval = false;
  std::string Describe() const;  // "needs labels; uses reference depth if present; ..."
};

class PlaceMatcher {
 public:
  virtual ~PlaceMatcher() = default;
  virtual std::string Name() const = 0;
  virtual PlaceMatcherCapabilities Capabilities() const { return {}; }
  // Canonical configuration string (for cache keys and reports).
  virtual std::string ConfigString() const = 0;
  // Called once before Score; keeps the (non-owning) context and may precompute
  // reference-side state.
  virtual void Prepare(const MatchContext& context) { context_ = context; }
  // Scores of `candidates` (reference frames) for query frame `query`, same order; lower is
  // better; +inf = no evidence. Thread-safe (called concurrently for different queries).
  virtual std::vector<double> Score(int query, const std::vector<int>& candidates) const = 0;

 protected:
  MatchContext context_;
};

using PlaceMatcherFactory = std::function<std::unique_ptr<PlaceMatcher>(YamlMap* options)>;
// Registers a backend; a second registration of a name replaces the first.
void RegisterPlaceMatcher(const std::string& name, PlaceMatcherFactory factory);
// Creates a backend by name; `options` (may be null = defaults) is read and Finish()ed by
// the backend. InputError with did-you-mean for an unknown name.
std::unique_ptr<PlaceMatcher> CreatePlaceMatcher(const std::string& name, YamlMap* options = nullptr);
// Registered names (aliases excluded), sorted.
std::vector<std::string> PlaceMatcherNames();
// `alias` creates `name` (an old name kept working: netvlad_top1 -> vlad_top1).
void RegisterPlaceMatcherAlias(const std::string& alias, const std::string& name);
// The registered name an alias stands for; any other name unchanged.
std::string CanonicalPlaceMatcherName(const std::string& name);
// One line per registered matcher (name, summary, capabilities) and one per alias, for
// --help texts.
std::string PlaceMatcherHelp();

// Where a candidate sits in its reference sequence of l frames (the reference's frame order):
//   centre: frames r + s j, j in [-floor(l/2), ceil(l/2)) (the default);
//   start:  j in [0, l), the candidate and the l - 1 frames after it;
//   end:    j in (-l, 0], the candidate and the l - 1 frames before it.
// Which frames see what the query sees depends on the geometry: a query whose camera faces
// the way the reference's frame numbers grow sees the places of the frames after the
// candidate (docs/method.md, "Where the sequence lies").
enum class SequenceAnchor { kCentre, kStart, kEnd };
inline constexpr const char* kSequenceAnchorConstraint = "one of centre, start, end";
std::string SequenceAnchorName(SequenceAnchor anchor);
// False for any name but centre, start, end.
bool ParseSequenceAnchor(const std::string& name, SequenceAnchor* anchor);

// The sequence parameters of one cell of a sweep's d x l x s grid.
struct SequenceCell {
  double depth_threshold_m = 20;  // d
  int seq_len = 12;               // l
  int frame_skip = 1;             // s
  SequenceAnchor anchor = SequenceAnchor::kCentre;
  int threads = 0;
  double global_weight = 0;  // g of seq2single's global term (matcher/seq2single.h); 0 = none.
};
// A matcher whose Capabilities().uses_sequence is evaluated by sweeps once per grid cell;
// it registers how to build itself for a cell from typed parameters (no YAML).
using SequenceMatcherFactory = std::function<std::unique_ptr<PlaceMatcher>(const SequenceCell& cell)>;
void RegisterSequenceMatcher(const std::string& name, SequenceMatcherFactory factory);
// The matcher `name` for one grid cell; InputError if `name` (or its alias) registered no
// cell factory.
std::unique_ptr<PlaceMatcher> CreateSequenceMatcher(const std::string& name, const SequenceCell& cell);
// Capabilities().uses_sequence of the registered matcher `name` (or its alias).
bool IsSequenceMatcher(const std::string& name);
// Capabilities().is_retrieval of the registered matcher `name` (or its alias).
bool IsRetrievalMatcher(const std::string& name);

// InputError naming the matcher, the traverse and what is missing when the data cannot give
// what `matcher` needs (label maps of both sides; a null dataset = seq2single folders, which
// have no labels). Cheap: reads no frame.
void CheckCapabilities(const PlaceMatcher& matcher, const Dataset* dataset,
                       const std::string& ref_traverse, const std::string& ref_camera,
                       const std::string& query_traverse, const std::string& query_camera);

// The decision for one query.
struct MatchResult {
  int query = 0;
  int match = -1;                                           // Best reference frame; -1 = miss.
  double score = std::numeric_limits<double>::infinity();  // Its score (+inf for a miss).
  std::vector<int> candidates;                              // Top-N, retrieval order.
  std::vector<double> scores;                               // Score of each candidate.
};

// Lowest finite score wins (ties: earlier retrieval rank); all +inf -> miss.
MatchResult Decide(int query, const std::vector<int>& candidates, const std::vector<double>& scores);

// Runs `matcher` over every query of the context (threads: 0 = all cores). Results are
// identical whatever the thread count.
std::vector<MatchResult> MatchAll(PlaceMatcher& matcher, const MatchContext& context,
                                  int threads = 0);

}  // namespace janus
