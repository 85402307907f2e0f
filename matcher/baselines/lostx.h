// LoST-X (Garg, Suenderhauf, Milford, RSS 2018, "LoST? Appearance-Invariant Place
// Recognition for Opposite Viewpoints using Visual Semantics") and the janus extension
// seq2single + layout check, as PlaceMatchers over the retrieval's top-N candidates.
//
// LoST descriptor (Sec. III-B): for every class s of {road, building, vegetation}, the centre
// mu_s = the mean conv feature over the class's pixels, then L_s = sum_i m_s(i) |x_i - mu_s|
// (m_s(i) the probability of class s at cell i), L2-normalised per class and concatenated.
// Semantic labels are the dataset's label maps: with hard labels, m_s(i) is the fraction of
// cell i's pixels of class s, and "the class's pixels" weight each cell by that fraction.
//
// Keypoints (Sec. III-C): channel argmax (matcher/keypoints.h); keypoint k is kept when the
// labels (majority class of its cell) agree in reference and query.
//
// Layout check (Sec. III-D): the query's x coordinates are mirrored for front-vs-rear
// (x -> W-1-x, W = grid columns); with per-channel descriptor distances d_k,
// w_k = max(d) - d_k, the layout score is the cosine distance between the w-weighted
// x-coordinate vectors of reference and query. Final score = layout score x LoST descriptor
// (cosine) distance; lowest wins.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "matcher/place_matcher.h"
#include "matcher/seq2single.h"

namespace janus {

// Semantic content of a frame's feature grid.
struct CellLabels {
  int rows = 0, cols = 0;
  int num_classes = 0;            // Classes of interest (LostXOptions::classes).
  std::vector<float> fraction;    // [cell * num_classes + s] fraction of the cell's pixels of class s.
  std::vector<uint8_t> majority;  // [cell] most frequent label id of the cell (ties: lower id).
};

// Bins a label map (CV_8UC1, H x W) onto a rows x cols grid: pixel (y, x) belongs to cell
// (y * rows / H, x * cols / W). InputError naming `what` if the map is smaller than the grid.
CellLabels ComputeCellLabels(const cv::Mat& labels, int rows, int cols,
                             const std::vector<int>& classes, const std::string& what);

// The LoST descriptor (num_classes x C floats, each class block L2-normalised; a class
// absent from the frame gives a zero block).
std::vector<float> LostDescriptor(const TensorView& tensor, const CellLabels& labels);

// Cosine distance 1 - <a, b> / (|a| |b|) of two equally long vectors (1 if either is 0).
double CosineDistance(const std::vector<float>& a, const std::vector<float>& b);

// The layout score of kept channels: d[i] descriptor distance, x_ref[i], x_query[i] grid
// columns of channel i's keypoint in reference and query; the query's x is mirrored
// (W - 1 - x, W = `width`) when `mirror_query`. 1 (worst) when fewer than 1 channel or all
// weights are 0.
double LayoutScore(const std::vector<float>& d, const std::vector<float>& x_ref,
                   const std::vector<float>& x_query, int width, bool mirror_query);

struct LostXOptions {
  std::vector<int> classes = {3, 2, 6};  // SYNTHIA ids: road, building, vegetation.
  bool layout_check = true;     // false: "LoST-X without the layout check" (mean distance).
  bool semantic_filter = true;  // Keep keypoints whose cell labels agree.
  bool mirror_query_x = true;   // Mirror the query's x (opposing viewpoints).
  int threads = 0;              // Threads for Prepare (0 = all cores).

  void Check() const;
  std::string ConfigString() const;
};

// "lostx" (layout_check = true) and "lostx_no_layout" (false).
class LostXMatcher : public PlaceMatcher {
 public:
  explicit LostXMatcher(const LostXOptions& options);
  std::string Name() const override { return options_.layout_check ? "lostx" : "lostx_no_layout"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  PlaceMatcherCapabilities Capabilities() const override {
    return {options_.layout_check
                ? "LoST-X (Garg et al. 2018): LoST distance x layout score of semantic keypoints"
                : "LoST-X without the layout check: mean distance of semantic keypoints",
            /*needs_labels=*/true};
  }
  // Reads both traverses' label maps (MatchTraverse::dataset, traverse, camera; InputError
  // when missing) and computes every frame's cell labels and LoST descriptor once.
  void Prepare(const MatchContext& context) override;
  std::vector<double> Score(int query, const std::vector<int>& candidates) const override;

  // The score of one (query, reference) pair from precomputed state (exposed for tests).
  double ScorePair(int query, int reference) const;

 private:
  struct Side {
    std::vector<CellLabels> labels;             // [frame]
    std::vector<std::vector<float>> lost;       // [frame] LoST descriptor
  };
  void PrepareSide(const MatchTraverse& t, Side* side) const;
  LostXOptions options_;
  Side ref_, query_;
};

struct Seq2SingleLayoutOptions {
  Seq2SingleOptions seq2single;  // d, l, s of the sequence-to-single score.
  bool mirror_query_x = true;    // Mirror the query's x (opposing viewpoints).

  void Check() const;
  std::string ConfigString() const;
};

// "seq2single+layout" (a janus extension; needs no labels, so it runs on imported images):
// the seq2single score (mean over channels of the
// minimum cosine distance over the kept keypoints of the reference sequence) multiplied by
// the layout score computed from, per channel, the reference keypoint that achieved the
// minimum (its frame's x coordinate) and the query keypoint. +inf when no keypoint is kept.
class Seq2SingleLayoutMatcher : public PlaceMatcher {
 public:
  explicit Seq2SingleLayoutMatcher(const Seq2SingleLayoutOptions& options);
  std::string Name() const override { return "seq2single+layout"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  // The layout check uses keypoint columns only, never labels: it runs on imported images.
  PlaceMatcherCapabilities Capabilities() const override {
    return {"seq2single score x layout score of the keypoints achieving its minima",
            /*needs_labels=*/false, /*uses_depth=*/true, /*uses_sequence=*/true};
  }
  void Prepare(const MatchContext& context) override;
  std::vector<double> Score(int query, const std::vector<int>& candidates) const override;

 private:
  Seq2SingleLayoutOptions options_;
  KeypointDepthTable depth_;
};

void ReadLostXOptions(YamlMap& map, LostXOptions* options);
void ReadSeq2SingleLayoutOptions(YamlMap& map, Seq2SingleLayoutOptions* options);

}  // namespace janus
