#include "experiments/train_features.h"

#include <algorithm>
#include <set>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "analysis/correspondence.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/rng.h"
#include "experiments/dense_loss.h"
#include "experiments/frame_loss.h"
#include "experiments/half_mean_loss.h"
#include "experiments/keypoint_loss.h"
#include "experiments/train_common.h"
#include "matcher/learned_net.h"
#include "matcher/parallel.h"

namespace fs = std::filesystem;
namespace F = torch::nn::functional;

namespace janus::experiments {
namespace {


// One camera of one traverse, every frame in memory.
struct View {
  int dataset = 0;
  std::string traverse, camera;
  std::string condition;                // The traverse's condition (TraverseInfo).
  Camera cam;
  std::vector<Pose> world_from_camera;
  std::vector<Eigen::Vector3d> centre;  // Camera centre in the world.
  std::vector<Eigen::Vector3d> axis;    // Optical axis in the world.
  std::vector<cv::Mat> rgb;             // CV_8UC3 BGR.
  std::vector<cv::Mat> depth;           // CV_32FC1.
  // CV_8UC1, 255 where the pixel shows a building closer than attention.depth_m (only with
  // TrainFeaturesOptions::attention.weight > 0).
  std::vector<cv::Mat> attention;
};

// near_building_depth_m > 0: also the attention targets (GT labels and depth).
std::vector<View> LoadViews(const std::vector<fs::path>& roots, const LearnedModelInfo& info,
                            int threads, double near_building_depth_m) {
  std::vector<View> views;
  long total = 0;
  for (size_t d = 0; d < roots.size(); ++d) {
    const Dataset ds = Dataset::Open(roots[d]);
    for (const std::string& t : ds.info().traverses) {
      const TraverseInfo ti = ds.ReadTraverse(t);
      const std::vector<FramePose> poses = ds.ReadPoses(t);
      for (const std::string& c : ti.cameras) {
        if (!ds.HasDepth(t, c)) continue;
        if (near_building_depth_m > 0 && !ds.HasLabels(t, c))
          JANUS_INPUT_ERROR(roots[d].string() << ": traverse " << t << ", camera " << c
                            << " has no labels; --attention-weight needs GT labels in every training dataset");
        View v;
        v.dataset = static_cast<int>(d);
        v.traverse = t;
        v.camera = c;
        v.condition = ti.condition;
        const MountedCamera mc = ds.ReadCalib(t, c);
        // Frames are resized to the model's input; the intrinsics scale with them.
        v.cam = mc.camera;
        const double sx = static_cast<double>(info.input_width) / mc.camera.width;
        const double sy = static_cast<double>(info.input_height) / mc.camera.height;
        v.cam.K.row(0) *= sx;
        v.cam.K.row(1) *= sy;
        v.cam.width = info.input_width;
        v.cam.height = info.input_height;
        for (const FramePose& p : poses) {
          const Pose wfc = WorldFromCamera(p.world_from_vehicle, mc.camera_from_vehicle);
          v.world_from_camera.push_back(wfc);
          v.centre.push_back(wfc.translation);
          v.axis.push_back(wfc.rotation * Eigen::Vector3d::UnitZ());
        }
        v.rgb.resize(poses.size());
        v.depth.resize(poses.size());
        if (near_building_depth_m > 0) v.attention.resize(poses.size());
        total += static_cast<long>(poses.size());
        views.push_back(std::move(v));
      }
    }
  }
  if (views.empty()) JANUS_INPUT_ERROR("train features: no traverse camera with depth in the training datasets");
  Progress progress("train: loading frames", total);
  for (View& v : views) {
    const Dataset ds = Dataset::Open(roots[v.dataset]);
    ParallelFor(static_cast<long>(v.rgb.size()), threads, [&](long i) {
      const cv::Size size(v.cam.width, v.cam.height);
      cv::Mat rgb = ds.ReadRgb(v.traverse, v.camera, static_cast<int>(i));
      cv::Mat depth = ds.ReadDepth(v.traverse, v.camera, static_cast<int>(i));
      if (rgb.size() != size) cv::resize(rgb, rgb, size, 0, 0, cv::INTER_AREA);
      if (depth.size() != size) cv::resize(depth, depth, size, 0, 0, cv::INTER_NEAREST);
      v.rgb[i] = rgb;
      v.depth[i] = depth;
      if (near_building_depth_m > 0) {
        cv::Mat labels = ds.ReadLabels(v.traverse, v.camera, static_cast<int>(i));
        if (labels.size() != size) cv::resize(labels, labels, size, 0, 0, cv::INTER_NEAREST);
        cv::Mat near = (depth > 0) & (depth < near_building_depth_m);  // NaN compares false: not near.
        v.attention[i] = (labels == kBuilding) & near;
      }
      progress.Tick();
    });
  }
  progress.Finish();
  return views;
}

struct Pair {
  int view_a = 0, frame_a = 0, view_b = 0, frame_b = 0;
  bool mirror_b = false;
  bool opposing = true;  // The cameras look in opposite directions.
  std::vector<int64_t> cells_a, cells_b;
  // Every correspondence of the pair (the keypoint loss): A's cell and its B cell (mirrored
  // with B), A's cells distinct.
  std::vector<int64_t> all_a, all_b;
  std::vector<int> negatives_b;  // Hard negatives of A: frames of view_b (TrainFeaturesOptions::hard_negatives.count).
  std::vector<int> frame_negatives_b;  // Frames of view_b for the frame loss (TrainFeaturesOptions::frame.weight).
};

// The global descriptor of every training frame in its own orientation, [frames, D] per
// view, from the model's head as it was when computed (hard-negative and frame-negative
// mining).
using DescriptorBank = std::vector<torch::Tensor>;

// Bank scores of every frame of B's view against A, in the pair's orientation.
std::vector<float> BankScores(const DescriptorBank& bank, const Pair& p, const LearnedModelInfo& info) {
  torch::Tensor candidates = bank[p.view_b];
  if (p.opposing && info.GlobalFromImage()) candidates = SwapHalves(candidates);
  const torch::Tensor score = candidates.mv(bank[p.view_a][p.frame_a]).contiguous();
  return std::vector<float>(score.data_ptr<float>(), score.data_ptr<float>() + score.numel());
}

// Picks each pair's frame negatives: frames of B's view between frame.negative_min_m and
// frame.negative_max_m from A, drawn with rng (none where the view has no such frame); with
// frame.negatives_mined, the ones `bank` scores closest to A beyond frame.negative_min_m.
void SampleFrameNegatives(const std::vector<View>& views, const TrainFeaturesOptions& o, Rng& rng,
                          const DescriptorBank& bank, std::vector<Pair>* pairs) {
  for (Pair& p : *pairs) {
    const View& A = views[p.view_a];
    const View& B = views[p.view_b];
    if (o.frame.negatives_mined) {
      p.frame_negatives_b = MostSimilarFramesBeyond(BankScores(bank, p, o.model), B.centre, A.centre[p.frame_a],
                                                    o.frame.negative_min_m, o.frame.negatives);
      continue;
    }
    std::vector<int> frames;
    for (size_t j = 0; j < B.centre.size(); ++j) {
      const double d = (B.centre[j] - A.centre[p.frame_a]).norm();
      if (d >= o.frame.negative_min_m && d <= o.frame.negative_max_m) frames.push_back(static_cast<int>(j));
    }
    const int k = std::min<int>(o.frame.negatives, static_cast<int>(frames.size()));
    for (int i = 0; i < k; ++i) {
      std::swap(frames[i], frames[rng.UniformInt(i, static_cast<int>(frames.size()) - 1)]);
      p.frame_negatives_b.push_back(frames[i]);
    }
  }
}

FrameBatch MakeFrameBatch(const std::vector<View>& views, const std::vector<Pair>& pairs,
                          const std::vector<uint8_t>& b_flipped, const TrainFeaturesOptions& o) {
  struct Ref { int view, frame; bool flipped; };
  std::vector<Ref> refs;
  for (size_t p = 0; p < pairs.size(); ++p) refs.push_back({pairs[p].view_b, pairs[p].frame_b, b_flipped[p] != 0});
  for (size_t p = 0; p < pairs.size(); ++p)
    for (int j : pairs[p].frame_negatives_b) refs.push_back({pairs[p].view_b, j, b_flipped[p] != 0});
  const long P = static_cast<long>(pairs.size()), X = static_cast<long>(refs.size());
  const int cells = (o.model.input_height / o.model.stride) * (o.model.input_width / o.model.stride);
  FrameBatch fb;
  fb.negatives = X - P;
  std::vector<uint8_t> near, valid;
  for (long x = 0; x < X; ++x) {
    const std::vector<uint8_t> n =
        NearCells(views[refs[x].view].depth[refs[x].frame], o.model.stride, refs[x].flipped, o.frame.depth_m);
    JANUS_CHECK(static_cast<int>(n.size()) == cells);
    near.insert(near.end(), n.begin(), n.end());
  }
  for (long p = 0; p < P; ++p) {
    const Eigen::Vector3d& a = views[pairs[p].view_a].centre[pairs[p].frame_a];
    for (long x = 0; x < X; ++x) {
      const View& v = views[refs[x].view];
      const bool same_dataset = v.dataset == views[pairs[p].view_a].dataset;
      valid.push_back(x == p || !same_dataset || (v.centre[refs[x].frame] - a).norm() >= o.frame.negative_min_m);
    }
  }
  fb.near = torch::tensor(near, torch::kUInt8).view({X, cells}).to(torch::kBool);
  fb.valid = torch::tensor(valid, torch::kUInt8).view({P, X}).to(torch::kBool);
  return fb;
}

DescriptorBank ComputeBank(LearnedNet& net, const std::vector<View>& views, const LearnedModelInfo& info) {
  torch::NoGradGuard no_grad;
  long total = 0;
  for (const View& v : views) total += static_cast<long>(v.rgb.size());
  Progress progress("train: descriptor bank (frames)", total, 10.0);
  DescriptorBank bank;
  // Eight frames a forward pass: about 250 frames/s on 2 cores for the tensor_mean head,
  // against 53 with 64 (measured on the training worlds, 2026-12-22).
  constexpr size_t kBatch = 8;
  for (const View& v : views) {
    std::vector<torch::Tensor> parts;
    for (size_t i = 0; i < v.rgb.size(); i += kBatch) {
      const std::vector<cv::Mat> batch(v.rgb.begin() + i, v.rgb.begin() + std::min(v.rgb.size(), i + kBatch));
      const torch::Tensor input = ImagesToInput(batch, info);
      parts.push_back(info.GlobalFromImage() ? net->GlobalOfImage(input) : net->Global(net->Dense(input)));
      progress.Tick(static_cast<long>(batch.size()));
    }
    bank.push_back(torch::cat(parts));
  }
  progress.Finish();
  return bank;
}

// Adds to each pair the hard_negatives.count frames of its B view, at least
// hard_negatives.distance_m from A, that the bank scores most similar to A (in the pair's
// orientation).
void MineHardNegatives(const std::vector<View>& views, const DescriptorBank& bank,
                       const TrainFeaturesOptions& o, std::vector<Pair>* pairs) {
  for (Pair& p : *pairs) {
    const View& A = views[p.view_a];
    const View& B = views[p.view_b];
    p.negatives_b = MostSimilarFramesBeyond(BankScores(bank, p, o.model), B.centre, A.centre[p.frame_a],
                                            o.hard_negatives.distance_m, o.hard_negatives.count);
  }
}

CovisibilityView ViewOf(const View& v, int frame) {
  return CovisibilityView{v.depth[frame], v.cam, v.world_from_camera[frame]};
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Every condition the focused pairs name is some training view's.
void CheckFocusConditions(const std::vector<View>& views, const TrainFeaturesOptions& o) {
  std::set<std::string> have;
  for (const View& v : views) have.insert(v.condition);
  for (const auto& [option, names] : {std::pair{"--focus-a-conditions", &o.focus_a_conditions},
                                      std::pair{"--focus-b-conditions", &o.focus_b_conditions}})
    for (const std::string& c : *names)
      if (!have.count(c)) {
        std::string list;
        for (const std::string& h : have) list += (list.empty() ? "" : ", ") + h;
        JANUS_INPUT_ERROR("train features: " << option << ": no training view has condition '" << c
                          << "' (the datasets' conditions: " << list << ")");
      }
}

// Samples the pairs of one step (deterministic for (seed, step)).
std::vector<Pair> SamplePairs(const std::vector<View>& views, const TrainFeaturesOptions& o, Rng& rng,
                              int grid_cols) {
  std::vector<long> cumulative;
  long total = 0;
  for (const View& v : views) cumulative.push_back(total += static_cast<long>(v.rgb.size()));
  CorrespondenceOptions co;
  co.stride = o.model.stride;
  std::vector<Pair> pairs;
  int attempts = 0;
  while (static_cast<int>(pairs.size()) < o.pairs_per_step) {
    if (++attempts > 2000 * o.pairs_per_step)
      JANUS_INPUT_ERROR("train features: cannot find " << o.pairs_per_step << " frame pairs with >= "
                        << o.min_correspondences << " correspondences within "
                        << o.max_pair_distance_m << " m in the training datasets (too few or too short traverses?)");
    // All pairs of a batch share the first pair's two views (traverse + camera, hence
    // conditions and directions), so only the place tells a pair's B from the others'.
    const bool fixed = !pairs.empty() && attempts < 500 * o.pairs_per_step;
    // A batch focused on conditions (o.focus_fraction): its first pair's A from the views of
    // focus_a_conditions, its B from those of focus_b_conditions.
    const bool focus = !fixed && o.focus_fraction > 0 && rng.Bernoulli(o.focus_fraction);
    int va, fa;
    if (fixed) {
      va = pairs.front().view_a;
      fa = rng.UniformInt(0, static_cast<int>(views[va].rgb.size()) - 1);
    } else if (focus) {
      std::vector<int> focused;
      long frames = 0;
      for (size_t v = 0; v < views.size(); ++v)
        if (Contains(o.focus_a_conditions, views[v].condition)) {
          focused.push_back(static_cast<int>(v));
          frames += static_cast<long>(views[v].rgb.size());
        }
      // Frames alike: a view is drawn as often as it has frames.
      long pick = static_cast<long>(rng.Uniform() * frames);
      va = focused.back();
      for (int v : focused) {
        const long n = static_cast<long>(views[v].rgb.size());
        if (pick < n) {
          va = v;
          break;
        }
        pick -= n;
      }
      fa = static_cast<int>(std::min<long>(pick, static_cast<long>(views[va].rgb.size()) - 1));
    } else {
      const long pick = static_cast<long>(rng.Uniform() * total);
      va = static_cast<int>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
      fa = static_cast<int>(pick - (va > 0 ? cumulative[va - 1] : 0));
    }
    const View& A = views[va];
    // Far from the other pairs of the batch (they are each other's negatives).
    bool close = false;
    for (const Pair& p : pairs)
      if (views[p.view_a].dataset == A.dataset &&
          (views[p.view_a].centre[p.frame_a] - A.centre[fa]).norm() < o.min_place_separation_m)
        close = true;
    if (close) continue;
    int vb;
    bool opposing;
    if (fixed) {
      vb = pairs.front().view_b;
      opposing = pairs.front().opposing;
    } else {
      opposing = rng.Bernoulli(o.opposing_fraction);
      std::vector<int> candidates;
      for (size_t v = 0; v < views.size(); ++v)
        if (views[v].dataset == A.dataset && static_cast<int>(v) != va &&
            (!focus || Contains(o.focus_b_conditions, views[v].condition)))
          candidates.push_back(static_cast<int>(v));
      if (candidates.empty()) continue;
      vb = candidates[rng.UniformInt(0, static_cast<int>(candidates.size()) - 1)];
    }
    const View& B = views[vb];
    std::vector<int> frames;
    for (size_t j = 0; j < B.centre.size(); ++j) {
      if ((B.centre[j] - A.centre[fa]).norm() > o.max_pair_distance_m) continue;
      const double dot = B.axis[j].dot(A.axis[fa]);
      if (opposing ? dot < -0.5 : dot > 0.5) frames.push_back(static_cast<int>(j));
    }
    if (frames.empty()) continue;
    const int fb = frames[rng.UniformInt(0, static_cast<int>(frames.size()) - 1)];
    const CorrespondenceResult c = CellCorrespondences(ViewOf(A, fa), ViewOf(B, fb), co);
    if (static_cast<int>(c.matches.size()) < o.min_correspondences) continue;
    Pair p;
    p.view_a = va;
    p.frame_a = fa;
    p.view_b = vb;
    p.frame_b = fb;
    p.opposing = opposing;
    p.mirror_b = o.mirror && rng.Bernoulli(0.5);
    // A seeded partial shuffle picks the sampled correspondences.
    std::vector<int> idx(c.matches.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
    const int m = std::min<int>(o.correspondences_per_pair, static_cast<int>(idx.size()));
    for (int i = 0; i < m; ++i) std::swap(idx[i], idx[rng.UniformInt(i, static_cast<int>(idx.size()) - 1)]);
    const auto cell_b = [&](const Correspondence& k) {  // B's cell, mirrored with B.
      return p.mirror_b ? (k.cell_b / grid_cols) * grid_cols + (grid_cols - 1 - k.cell_b % grid_cols) : k.cell_b;
    };
    for (int i = 0; i < m; ++i) {
      p.cells_a.push_back(c.matches[idx[i]].cell_a);
      p.cells_b.push_back(cell_b(c.matches[idx[i]]));
    }
    if (o.keypoint.weight > 0) {
      for (const Correspondence& k : c.matches) {
        p.all_a.push_back(k.cell_a);
        p.all_b.push_back(cell_b(k));
      }
    }
    pairs.push_back(std::move(p));
  }
  return pairs;
}

struct StepLoss {
  torch::Tensor total;
  double dense = 0, global = 0;
  double absolute = 0;                            // The absolute cosine loss (0 when off).
  double half_mean = 0;                           // The half-mean place loss (0 when off).
  double frame = 0;                               // The frame loss (0 when off).
  double keypoint = 0;                            // The keypoint loss (0 when off).
  double keypoint_agreement = 0;                  // Share of channels whose argmaxes correspond (KeypointLoss).
  double keypoint_spread = 0;                     // The keypoints' spread term (0 when off).
  double keypoint_frame = 0;                      // The keypoint frame loss (0 when off).
  double keypoint_frame_top1 = 0;                 // Share of views whose own pair ranks first (KeypointFrameLoss).
  double keypoint_frame_margin = 0;               // Mean keypoint cosine of pairs minus that of other combinations.
  double attention = 0;                           // The attention loss (0 when off).
  double cos_corresponding = 0, cos_other = 0;    // Mean cosine of the sampled cells' pairs.
  // The dense softmax's mean mass on the target cell, and on the target's whole frame (the
  // right place; chance 1 / pairs): what outranks the true cell, its own view or other places.
  double mass_target = 0, mass_target_frame = 0;
};

// Place InfoNCE of A's and B's global descriptors [P, D]. Halves heads: every B in its own
// pair's orientation (halves exchanged when the pair's cameras look in opposite directions).
// (Negatives in the better of both orientations, as retrieval compares, made a random
// branch score above ln P and training collapsed every descriptor into one: measured.)
// Hard negatives gn ([N, D], the pairs' negatives_b in order, each in its own orientation)
// are extra columns of A -> B only.
torch::Tensor PlaceLoss(const torch::Tensor& ga, const torch::Tensor& gb, const torch::Tensor& gn,
                        const std::vector<Pair>& pairs, bool halves, double temperature) {
  const long P = ga.size(0);
  const torch::Tensor diag = torch::arange(P, torch::kLong);
  torch::Tensor logits;
  torch::Tensor negatives;  // [P, N]
  if (!halves) {
    logits = ga.mm(gb.t());
  } else {
    std::vector<uint8_t> opposing(P), negative_opposing;
    for (long p = 0; p < P; ++p) {
      opposing[p] = pairs[p].opposing;
      negative_opposing.insert(negative_opposing.end(), pairs[p].negatives_b.size(), pairs[p].opposing);
    }
    const torch::Tensor opp = torch::tensor(opposing, torch::kBool).view({P, 1});
    logits = ga.mm(torch::where(opp, SwapHalves(gb), gb).t());  // Column j in pair j's orientation.
    if (gn.defined() && gn.size(0) > 0) {
      const torch::Tensor nopp =
          torch::tensor(negative_opposing, torch::kBool).view({static_cast<long>(negative_opposing.size()), 1});
      negatives = ga.mm(torch::where(nopp, SwapHalves(gn), gn).t());
    }
  }
  logits = logits / temperature;
  const torch::Tensor a_to_b = negatives.defined() ? torch::cat({logits, negatives / temperature}, 1) : logits;
  return 0.5 * (F::cross_entropy(a_to_b, diag) + F::cross_entropy(logits.t(), diag));
}

// The attention targets of a batch at the branch's cell grid [N, 1, rows, cols]: the share of
// each cell's pixels that are near building.
torch::Tensor AttentionTargets(const std::vector<cv::Mat>& masks, long rows, long cols) {
  torch::Tensor t = torch::empty({static_cast<long>(masks.size()), 1, rows, cols}, torch::kFloat32);
  float* out = t.data_ptr<float>();
  for (size_t i = 0; i < masks.size(); ++i) {
    cv::Mat f, cell;
    masks[i].convertTo(f, CV_32FC1, 1.0 / 255.0);
    // Exact box averages over the cells the branch's strides cover (padding: the last
    // row or column may be partial).
    cv::resize(f, cell, cv::Size(static_cast<int>(cols), static_cast<int>(rows)), 0, 0, cv::INTER_AREA);
    std::memcpy(out + i * rows * cols, cell.ptr<float>(), sizeof(float) * rows * cols);
  }
  return t;
}

StepLoss Loss(LearnedNet& net, const std::vector<Pair>& pairs, const std::vector<cv::Mat>& images,
              const std::vector<cv::Mat>& attention, const TrainFeaturesOptions& o,
              const FrameBatch* frames = nullptr) {
  const long P = static_cast<long>(pairs.size());
  // A's, B's, the hard negatives, then the frame negatives.
  const torch::Tensor all_input = ImagesToInput(images, o.model);
  const long frame_negative_images = frames ? frames->negatives : 0;
  const torch::Tensor input = all_input.slice(0, 0, all_input.size(0) - frame_negative_images);
  const bool halves = o.model.GlobalFromImage();
  StepLoss out;
  torch::Tensor dense_loss;
  torch::Tensor dense;
  if (!o.global_only) {
    torch::Tensor dense_input = input.slice(0, 0, 2 * P);
    if (frame_negative_images > 0)
      dense_input = torch::cat({dense_input, all_input.slice(0, input.size(0), all_input.size(0))});
    const torch::Tensor dense_all = net->Dense(dense_input);  // [2P + N, C, h, w]
    dense = dense_all.slice(0, 0, 2 * P);
    const long C = dense.size(1), cells = dense.size(2) * dense.size(3);
    const torch::Tensor desc_all =
        F::normalize(dense_all, F::NormalizeFuncOptions().dim(1)).flatten(2).transpose(1, 2);  // [2P + N, cells, C]
    const torch::Tensor desc = desc_all.slice(0, 0, 2 * P);
    const torch::Tensor bank_a = desc.slice(0, 0, P).reshape({P * cells, C});
    const torch::Tensor bank_b = desc.slice(0, P, 2 * P).reshape({P * cells, C});
    const long rows = dense.size(2), cols = dense.size(3);
    std::vector<torch::Tensor> logits, targets, left_out;
    const double inv_t = 1.0 / o.temperature;
    for (long p = 0; p < P; ++p) {
      const torch::Tensor ia = torch::tensor(pairs[p].cells_a, torch::kLong);
      const torch::Tensor ib = torch::tensor(pairs[p].cells_b, torch::kLong);
      const torch::Tensor qa = desc[p].index_select(0, ia);
      const torch::Tensor qb = desc[P + p].index_select(0, ib);
      logits.push_back(qa.mm(bank_b.t()) * inv_t);
      targets.push_back(ib + p * cells);
      logits.push_back(qb.mm(bank_a.t()) * inv_t);
      targets.push_back(ia + p * cells);
      if (o.dense_exclude_radius > 0) {
        left_out.push_back(NearTargetMask(pairs[p].cells_b, rows, cols, o.dense_exclude_radius, p * cells, P * cells));
        left_out.push_back(NearTargetMask(pairs[p].cells_a, rows, cols, o.dense_exclude_radius, p * cells, P * cells));
      }
    }
    const torch::Tensor all_logits = torch::cat(logits), all_targets = torch::cat(targets);
    const torch::Tensor masked = left_out.empty() ? all_logits : all_logits.masked_fill(torch::cat(left_out), -1e9);
    dense_loss = F::cross_entropy(masked, all_targets);
    out.dense = dense_loss.item<double>();
    // Cosines of the sampled cells with their corresponding cell and with every other cell of
    // the batch: seq2single compares keypoints by absolute cosine distance, InfoNCE only ranks.
    const torch::Tensor cosine = all_logits * o.temperature;
    const torch::Tensor positive = cosine.gather(1, all_targets.unsqueeze(1));
    const torch::Tensor other = torch::ones_like(cosine).scatter_(1, all_targets.unsqueeze(1), 0.0);
    const torch::Tensor other_count = other.sum();
    out.cos_corresponding = positive.mean().item<double>();
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor p = torch::softmax(masked, 1);  // [rows, P * cells]
      out.mass_target = p.gather(1, all_targets.unsqueeze(1)).mean().item<double>();
      const torch::Tensor frame_of_target = torch::div(all_targets, cells, "floor");
      const torch::Tensor per_frame = p.reshape({p.size(0), P, cells}).sum(2);  // [rows, P]
      out.mass_target_frame = per_frame.gather(1, frame_of_target.unsqueeze(1)).mean().item<double>();
    }
    out.cos_other = ((cosine * other).sum() / other_count).item<double>();
    if (o.absolute_weight > 0) {
      const torch::Tensor absolute = (1 - positive).pow(2).mean() + (cosine.pow(2) * other).sum() / other_count;
      out.absolute = absolute.item<double>();
      dense_loss = dense_loss + o.absolute_weight * absolute;
    }
    if (o.keypoint.weight > 0) {
      torch::Tensor keypoint = torch::zeros({}, torch::kFloat32);
      for (long p = 0; p < P; ++p) {
        double agreement = 0;
        keypoint = keypoint + KeypointLoss(dense[p], dense[P + p], pairs[p].all_a, pairs[p].all_b,
                                           o.keypoint.temperature, &agreement, o.keypoint.whole_image);
        out.keypoint_agreement += agreement / static_cast<double>(P);
      }
      keypoint = keypoint / static_cast<double>(P);
      out.keypoint = keypoint.item<double>();
      dense_loss = dense_loss + o.keypoint.weight * keypoint;
      if (o.keypoint.spread_weight > 0) {
        torch::Tensor spread = torch::zeros({}, torch::kFloat32);
        for (long v = 0; v < 2 * P; ++v) spread = spread + KeypointSpread(dense[v], o.keypoint.temperature);
        spread = spread / static_cast<double>(2 * P);
        out.keypoint_spread = spread.item<double>();
        dense_loss = dense_loss + o.keypoint.spread_weight * spread;
      }
    }
    if (o.keypoint.frame_weight > 0) {
      const bool near = frames && o.keypoint.frame_near_negatives;
      const torch::Tensor refs = near ? dense_all.slice(0, P, dense_all.size(0)) : dense.slice(0, P, 2 * P);
      const torch::Tensor kf = KeypointFrameLoss(dense.slice(0, 0, P), refs, o.keypoint.frame_temperature,
                                                 &out.keypoint_frame_top1, &out.keypoint_frame_margin,
                                                 near ? &frames->valid : nullptr);
      out.keypoint_frame = kf.item<double>();
      dense_loss = dense_loss + o.keypoint.frame_weight * kf;
    }
    if (frames && o.frame.weight > 0) {
      const torch::Tensor frame = FrameLoss(desc_all, *frames, o.frame.temperature);
      out.frame = frame.item<double>();
      dense_loss = dense_loss + o.frame.weight * frame;
    }
    if (o.half_mean_weight > 0) {
      // The B's, then the frame negatives (each of its pair's B's view), in their pairs' orientation.
      std::vector<uint8_t> exchange;
      for (const Pair& p : pairs) exchange.push_back(p.opposing);
      if (frames)
        for (const Pair& p : pairs) exchange.insert(exchange.end(), p.frame_negatives_b.size(), p.opposing);
      const torch::Tensor half_mean = HalfMeanPlaceLoss(HalfMeanDescriptors(dense_all), P, exchange,
                                                        frames ? frames->valid : torch::Tensor(), o.half_mean_temperature);
      out.half_mean = half_mean.item<double>();
      dense_loss = dense_loss + o.half_mean_weight * half_mean;
    }
  }
  torch::Tensor weight_logits, target, teacher;
  if (o.attention.weight > 0) {
    const auto [rows, cols] = LearnedNetImpl::GlobalGrid(o.model.global_head, input.size(2), input.size(3));
    target = AttentionTargets(attention, rows, cols);
    if (o.attention.teacher) teacher = target + 0.02;
  }
  const torch::Tensor g =
      halves ? net->GlobalOfImage(input, o.attention.weight > 0 ? &weight_logits : nullptr,
                                  teacher.defined() ? &teacher : nullptr)
             : net->Global(o.global_through_trunk ? dense : dense.detach());
  torch::Tensor attention_loss;
  if (o.attention.weight > 0) {
    // GlobalGrid must describe the branch: the targets were built before it ran.
    JANUS_CHECK_MSG(weight_logits.size(2) == target.size(2) && weight_logits.size(3) == target.size(3),
                    "attention targets " << target.size(2) << "x" << target.size(3) << " but the branch's grid is "
                                         << weight_logits.size(2) << "x" << weight_logits.size(3));
    attention_loss = F::binary_cross_entropy_with_logits(weight_logits, target);
    out.attention = attention_loss.item<double>();
  }
  const torch::Tensor global_loss = PlaceLoss(g.slice(0, 0, P), g.slice(0, P, 2 * P),
                                              g.slice(0, 2 * P, g.size(0)), pairs, halves, o.global_temperature);
  out.total = o.global_only ? o.global_weight * global_loss : dense_loss + o.global_weight * global_loss;
  if (attention_loss.defined()) out.total = out.total + o.attention.weight * attention_loss;
  out.global = global_loss.item<double>();
  return out;
}

double LearningRate(const TrainFeaturesOptions& o, long step) {
  return WarmupCosineLearningRate(o.learning_rate, o.steps, step);
}

}  // namespace

void TrainFeaturesOptions::Check() const {
  JANUS_CHECK_OPTION(TrainFeaturesOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainFeaturesOptions, output, !output.empty() && output.extension() == ".yaml");
  JANUS_CHECK_OPTION(TrainFeaturesOptions, steps, steps >= 1 && steps <= 10000000);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, max_minutes, max_minutes >= 0);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, pairs_per_step, pairs_per_step >= 2 && pairs_per_step <= 256);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, correspondences_per_pair, correspondences_per_pair >= 1 && correspondences_per_pair <= 100000);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, min_correspondences, min_correspondences >= 1);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, max_pair_distance_m, max_pair_distance_m > 0 && std::isfinite(max_pair_distance_m));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, min_place_separation_m, min_place_separation_m >= 0 && std::isfinite(min_place_separation_m));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, opposing_fraction, opposing_fraction >= 0 && opposing_fraction <= 1);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, focus_fraction, focus_fraction >= 0 && focus_fraction <= 1);
  if (focus_fraction > 0)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, focus_fraction,
                       !focus_a_conditions.empty() && !focus_b_conditions.empty());
  JANUS_CHECK_OPTION(TrainFeaturesOptions, learning_rate, learning_rate > 0 && learning_rate < 1);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, temperature, temperature > 0 && temperature <= 10);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, global_temperature, global_temperature > 0 && global_temperature <= 10);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, global_weight, global_weight >= 0 && std::isfinite(global_weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, dense_exclude_radius, dense_exclude_radius >= 0 && dense_exclude_radius <= 4);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, absolute_weight, absolute_weight >= 0 && std::isfinite(absolute_weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, half_mean_weight, half_mean_weight >= 0 && std::isfinite(half_mean_weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, half_mean_temperature, half_mean_temperature > 0 && half_mean_temperature <= 10);
  if (half_mean_weight > 0) JANUS_CHECK_OPTION(TrainFeaturesOptions, half_mean_weight, !global_only && !mirror);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, validate_every, validate_every >= 0);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, checkpoint_every, checkpoint_every >= 1);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, threads, threads >= 0 && threads <= 256);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, hard_negatives.count, hard_negatives.count >= 0 && hard_negatives.count <= 64);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, bank_every, bank_every >= 1);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, hard_negatives.distance_m,
                     hard_negatives.distance_m >= 0 && std::isfinite(hard_negatives.distance_m));
  if (hard_negatives.count > 0)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, hard_negatives.count, model.GlobalFromImage());
  JANUS_CHECK_OPTION(TrainFeaturesOptions, attention.weight, attention.weight >= 0 && std::isfinite(attention.weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.weight, frame.weight >= 0 && std::isfinite(frame.weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.negatives, frame.negatives >= 0 && frame.negatives <= 64);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.depth_m, frame.depth_m > 0 && std::isfinite(frame.depth_m));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.negative_min_m,
                     frame.negative_min_m >= 0 && std::isfinite(frame.negative_min_m));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.negative_max_m,
                     frame.negative_max_m >= frame.negative_min_m && std::isfinite(frame.negative_max_m));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.temperature, frame.temperature > 0 && frame.temperature <= 10);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.weight, keypoint.weight >= 0 && std::isfinite(keypoint.weight));
  JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.temperature, keypoint.temperature > 0 && keypoint.temperature <= 10);
  if (keypoint.weight > 0) JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.weight, !global_only);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.spread_weight,
                     keypoint.spread_weight >= 0 && std::isfinite(keypoint.spread_weight) &&
                         (keypoint.spread_weight == 0 || keypoint.weight > 0));
  if (frame.weight > 0) JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.weight, !global_only);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.frame_weight,
                     keypoint.frame_weight >= 0 && std::isfinite(keypoint.frame_weight));
  if (keypoint.frame_weight > 0)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.frame_weight, !global_only && pairs_per_step >= 2);
  if (frame.negatives_mined)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, frame.negatives_mined,
                       (frame.weight > 0 || keypoint.frame_near_negatives) && frame.negatives > 0);
  if (keypoint.frame_near_negatives)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.frame_near_negatives, keypoint.frame_weight > 0 && frame.negatives > 0);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, keypoint.frame_temperature,
                     keypoint.frame_temperature > 0 && keypoint.frame_temperature <= 10);
  JANUS_CHECK_OPTION(TrainFeaturesOptions, attention.depth_m, attention.depth_m > 0 && std::isfinite(attention.depth_m));
  if (attention.weight > 0)
    JANUS_CHECK_OPTION(TrainFeaturesOptions, attention.weight, model.GlobalFromImage());
  if (attention.teacher) JANUS_CHECK_OPTION(TrainFeaturesOptions, attention.teacher, attention.weight > 0);
  model.Check();
  // A fused facade_colour head's tensor_mean part is no loss's business here (the losses see
  // the colour part only): it must come trained from --init-from and stay as it is, which
  // --global-only guarantees (the trunk and that head are frozen).
  if (model.global_tensor_weight > 0) {
    JANUS_CHECK_OPTION(TrainFeaturesOptions, global_only, global_only);
    JANUS_CHECK_OPTION(TrainFeaturesOptions, init_from, !init_from.empty());
  }
  if (global_only) {
    JANUS_CHECK_OPTION(TrainFeaturesOptions, global_only, model.GlobalFromImage());
    // Something must train the branch: the place loss, the attention loss or both.
    JANUS_CHECK_OPTION(TrainFeaturesOptions, global_weight, global_weight > 0 || attention.weight > 0);
    JANUS_CHECK_OPTION(TrainFeaturesOptions, mirror, !mirror);
  }
}

ValidationPoint ValidateGlobal(const LearnedModel& model, const fs::path& root, int threads) {
  const Dataset ds = Dataset::Open(root);
  std::string ref;
  std::string ref_direction;
  for (const std::string& t : ds.info().traverses) {
    const TraverseInfo ti = ds.ReadTraverse(t);
    if (std::find(ti.cameras.begin(), ti.cameras.end(), "rear") != ti.cameras.end()) {
      ref = t;
      ref_direction = ti.direction;
      break;
    }
  }
  if (ref.empty()) JANUS_INPUT_ERROR(root.string() << ": validation needs a traverse with a rear camera");
  // Retrieval's descriptors (with the halves exchanged for the queries: front vs rear are
  // opposing views).
  auto globals = [&](const std::string& t, const std::string& cam, bool exchange) {
    const int n = ds.ReadTraverse(t).num_frames;
    std::vector<Eigen::VectorXf> g(n);
    ParallelFor(n, threads, [&](long i) {
      const cv::Mat rgb = ds.ReadRgb(t, cam, static_cast<int>(i));
      std::vector<float> v = model.GlobalFromImage() ? model.GlobalOfImage(rgb) : model.Global(model.Extract(rgb).View());
      if (exchange && model.GlobalFromImage()) model.ExchangeHalves(v.data());
      v = model.RetrievalDescriptor(std::move(v), model.GlobalFromImage() && model.TooDark(rgb));
      g[i] = Eigen::Map<const Eigen::VectorXf>(v.data(), static_cast<long>(v.size()));
    });
    return g;
  };
  const auto ref_g = globals(ref, "rear", false);
  const auto ref_poses = ds.ReadPoses(ref);
  ValidationPoint v;
  double hit30 = 0, hit60 = 0, chance = 0;
  for (const std::string& t : ds.info().traverses) {
    if (t == ref) continue;
    const TraverseInfo ti = ds.ReadTraverse(t);
    if (ti.direction != ref_direction ||
        std::find(ti.cameras.begin(), ti.cameras.end(), "front") == ti.cameras.end())
      continue;
    const auto q_g = globals(t, "front", true);
    const auto q_poses = ds.ReadPoses(t);
    for (size_t q = 0; q < q_g.size(); ++q) {
      int best = 0;
      double best_dot = -2;
      int within = 0;
      const Eigen::Vector3d qp = q_poses[q].world_from_vehicle.translation;
      for (size_t r = 0; r < ref_g.size(); ++r) {
        const double dot = q_g[q].dot(ref_g[r]);
        if (dot > best_dot) best_dot = dot, best = static_cast<int>(r);
        if ((ref_poses[r].world_from_vehicle.translation - qp).head<2>().norm() <= 60) ++within;
      }
      const double d = (ref_poses[best].world_from_vehicle.translation - qp).head<2>().norm();
      hit30 += d <= 30;
      hit60 += d <= 60;
      chance += static_cast<double>(within) / ref_g.size();
      ++v.queries;
    }
  }
  if (v.queries > 0) {
    v.recall_at_30m = hit30 / v.queries;
    v.recall_at_60m = hit60 / v.queries;
    v.chance_at_60m = chance / v.queries;
  }
  return v;
}

std::vector<int> MostSimilarFramesBeyond(const std::vector<float>& score, const std::vector<Eigen::Vector3d>& centres,
                                         const Eigen::Vector3d& a, double min_distance_m, int k) {
  JANUS_CHECK(score.size() == centres.size() && k >= 0);
  std::vector<std::pair<float, int>> ranked;
  for (size_t j = 0; j < centres.size(); ++j)
    if ((centres[j] - a).norm() >= min_distance_m) ranked.push_back({-score[j], static_cast<int>(j)});
  const size_t n = std::min<size_t>(k, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + n, ranked.end());
  std::vector<int> out;
  for (size_t i = 0; i < n; ++i) out.push_back(ranked[i].second);
  return out;
}

TrainSummary TrainFeatures(const TrainFeaturesOptions& options) {
  options.Check();
  TrainFeaturesOptions o = options;
  const int threads = ResolveThreads(o.threads);
  torch::set_num_threads(threads);
  const fs::path ckpt = CheckpointDirFor(o.output, o.checkpoint_dir);

  TrainCheckpointState start;
  const std::unique_ptr<LearnedModel> model = StartTraining<LearnedModel>(o, ckpt, "train", &start);
  LearnedNet net = model->holder().net;
  net->train();
  if (o.global_only) TRAIN_LOG("train: global branch only (" << net->GlobalBranchParameters().size() << " tensors)");
  torch::optim::Adam adam(o.global_only ? net->GlobalBranchParameters() : net->parameters(),
                          torch::optim::AdamOptions(o.learning_rate));
  if (start.step > 0) LoadOptimizerState(ckpt, adam);

  const std::vector<View> views =
      LoadViews(o.datasets, o.model, threads, o.attention.weight > 0 ? o.attention.depth_m : 0.0);
  const int grid_cols = o.model.input_width / o.model.stride;
  if (o.focus_fraction > 0) CheckFocusConditions(views, o);

  TrainingLoopState<TrainSummary> run(ckpt, start.step);
  auto elapsed = [&] { return run.elapsed(); };
  auto validate = [&](long step) {
    if (o.validation.empty()) return;
    net->eval();
    const ValidationPoint v = ValidateGlobal(*model, o.validation, threads);
    net->train();
    ValidationPoint p = v;
    p.step = step;
    run.summary.validation.push_back(p);
    TRAIN_LOG("train: step " << step << " validation (" << v.queries << " opposing-view queries): "
                   << "global top-1 within 30 m " << v.recall_at_30m << ", within 60 m " << v.recall_at_60m
                   << " (chance " << v.chance_at_60m << ")");
    std::ostringstream l;
    l << step << "," << v.recall_at_30m << "," << v.recall_at_60m << "," << v.chance_at_60m << "," << v.queries;
    AppendCsvLine(run.val_csv, "step,global_top1_within_30m,global_top1_within_60m,chance_within_60m,queries", l.str());
  };
  auto save = [&](long step) {
    SaveTrainingCheckpoint(*model, ckpt, adam, step, [&] { return start.seconds + elapsed(); });
  };

  Progress progress("train features (steps)", o.steps - start.step, 10.0);
  long step = start.step;
  enum Term { kDense, kGlobal, kAbsolute, kAttention, kFrame, kCosCorresponding, kCosOther, kKeypoint, kKeypointAgreement, kKeypointSpread,
             kKeypointFrame, kKeypointFrameTop1, kKeypointFrameMargin, kMassTarget, kMassTargetFrame, kHalfMean, kTerms };
  LossWindow window(kTerms);
  DescriptorBank bank;
  for (; step < o.steps; ++step) {
    if (TrainingMustStop(run.stop, o.max_minutes, elapsed())) {
      run.summary.interrupted = true;
      break;
    }
    Rng rng(DeriveSeed(o.seed, "train-step-" + std::to_string(step)));
    std::vector<Pair> pairs = SamplePairs(views, o, rng, grid_cols);
    if (o.hard_negatives.count > 0 || o.frame.negatives_mined) {
      if (bank.empty() || step % o.bank_every == 0) {
        net->eval();
        bank = ComputeBank(net, views, o.model);
        net->train();
      }
      if (o.hard_negatives.count > 0) MineHardNegatives(views, bank, o, &pairs);
    }
    std::vector<cv::Mat> images(2 * pairs.size());
    const bool attend = o.attention.weight > 0;
    std::vector<cv::Mat> masks(attend ? 2 * pairs.size() : 0);  // Flipped as their images.
    std::vector<uint8_t> both_mirrored(pairs.size(), 0);
    // Flips go to new images: the stored frames are shared by every step.
    auto flipped = [](const cv::Mat& m) { cv::Mat f; cv::flip(m, f, 1); return f; };
    for (size_t p = 0; p < pairs.size(); ++p) {
      cv::Mat a = views[pairs[p].view_a].rgb[pairs[p].frame_a];
      cv::Mat b = views[pairs[p].view_b].rgb[pairs[p].frame_b];
      cv::Mat ma, mb;
      if (attend) {
        ma = views[pairs[p].view_a].attention[pairs[p].frame_a];
        mb = views[pairs[p].view_b].attention[pairs[p].frame_b];
      }
      if (pairs[p].mirror_b) {
        b = flipped(b);
        if (attend) mb = flipped(mb);
      }
      if (o.global_only && rng.Bernoulli(0.5)) {  // Both mirrored: the halves' relation stays.
        a = flipped(a);
        b = flipped(b);
        if (attend) {
          ma = flipped(ma);
          mb = flipped(mb);
        }
        both_mirrored[p] = 1;
      }
      if (attend) {
        masks[p] = ma;
        masks[pairs.size() + p] = mb;
      }
      images[p] = o.augment ? AugmentPhotometric(a, rng, o.augment_colour) : a;
      images[pairs.size() + p] = o.augment ? AugmentPhotometric(b, rng, o.augment_colour) : b;
    }
    // Hard negatives after every pair (their draws leave the pairs' as without them), each
    // flipped as its pair's B.
    for (size_t p = 0; p < pairs.size(); ++p)
      for (int j : pairs[p].negatives_b) {
        cv::Mat n = views[pairs[p].view_b].rgb[j];
        const bool flip = pairs[p].mirror_b != static_cast<bool>(both_mirrored[p]);
        if (flip) n = flipped(n);
        images.push_back(o.augment ? AugmentPhotometric(n, rng, o.augment_colour) : n);
        if (attend) {
          const cv::Mat& m = views[pairs[p].view_b].attention[j];
          masks.push_back(flip ? flipped(m) : m);
        }
      }
    // Frame negatives last (their draws leave everything before as without them), each
    // flipped as its pair's B.
    std::unique_ptr<FrameBatch> frames;
    if (o.frame.weight > 0 || o.keypoint.frame_near_negatives) {
      SampleFrameNegatives(views, o, rng, bank, &pairs);
      std::vector<uint8_t> b_flipped(pairs.size());
      for (size_t p = 0; p < pairs.size(); ++p) b_flipped[p] = pairs[p].mirror_b != static_cast<bool>(both_mirrored[p]);
      for (size_t p = 0; p < pairs.size(); ++p)
        for (int j : pairs[p].frame_negatives_b) {
          cv::Mat n = views[pairs[p].view_b].rgb[j];
          if (b_flipped[p]) n = flipped(n);
          images.push_back(o.augment ? AugmentPhotometric(n, rng, o.augment_colour) : n);
        }
      frames = std::make_unique<FrameBatch>(MakeFrameBatch(views, pairs, b_flipped, o));
    }
    for (auto& g : adam.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(LearningRate(o, step));
    adam.zero_grad();
    StepLoss loss = Loss(net, pairs, images, masks, o, frames.get());
    loss.total.backward();
    adam.step();
    const double total = loss.dense + o.global_weight * loss.global + o.absolute_weight * loss.absolute +
                         o.half_mean_weight * loss.half_mean +
                         o.attention.weight * loss.attention + o.frame.weight * loss.frame +
                         o.keypoint.weight * loss.keypoint + o.keypoint.spread_weight * loss.keypoint_spread +
                         o.keypoint.frame_weight * loss.keypoint_frame;
    if (!std::isfinite(total)) JANUS_FAILURE("train features: loss is " << total << " at step " << step);
    run.losses.push_back(total);
    window.Add({loss.dense, loss.global, loss.absolute, loss.attention, loss.frame, loss.cos_corresponding,
                loss.cos_other, loss.keypoint, loss.keypoint_agreement, loss.keypoint_spread, loss.keypoint_frame,
                loss.keypoint_frame_top1, loss.keypoint_frame_margin, loss.mass_target, loss.mass_target_frame,
                loss.half_mean});
    progress.Tick();
    if ((step + 1) % 25 == 0) {
      std::ostringstream l;
      l << step + 1 << "," << window.Mean(kDense) << "," << window.Mean(kGlobal) << "," << LearningRate(o, step)
        << "," << start.seconds + elapsed() << "," << window.Mean(kMassTarget) << "," << window.Mean(kMassTargetFrame);
      if (o.frame.weight > 0) l << "," << window.Mean(kFrame);
      if (o.keypoint.weight > 0) l << "," << window.Mean(kKeypoint) << "," << window.Mean(kKeypointAgreement);
      if (o.keypoint.spread_weight > 0) l << "," << window.Mean(kKeypointSpread);
      if (o.keypoint.frame_weight > 0)
        l << "," << window.Mean(kKeypointFrame) << "," << window.Mean(kKeypointFrameTop1) << ","
          << window.Mean(kKeypointFrameMargin);
      if (o.half_mean_weight > 0) l << "," << window.Mean(kHalfMean);
      AppendCsvLine(run.log_csv,
                    std::string("step,dense_infonce,place_infonce,learning_rate,seconds,dense_mass_on_target,"
                                "dense_mass_on_target_frame") +
                        (o.frame.weight > 0 ? ",frame_infonce" : "") +
                        (o.keypoint.weight > 0 ? ",keypoint_cross_entropy,keypoint_argmax_agreement" : "") +
                        (o.keypoint.spread_weight > 0 ? ",keypoint_spread" : "") +
                        (o.keypoint.frame_weight > 0
                             ? ",keypoint_frame_infonce,keypoint_frame_own_pair_first_share,keypoint_frame_cosine_margin"
                             : "") +
                        (o.half_mean_weight > 0 ? ",half_mean_place_infonce" : ""),
                    l.str());
      const auto optional = [&](double weight, const char* name, Term term) {
        std::ostringstream text;
        if (weight > 0) text << " " << name << " " << std::to_string(window.Mean(term));
        return text.str();
      };
      TRAIN_LOG("train: step " << step + 1 << "/" << o.steps << " dense " << window.Mean(kDense) << " place "
                               << window.Mean(kGlobal) << optional(o.absolute_weight, "absolute", kAbsolute)
                               << optional(o.attention.weight, "attention", kAttention)
                               << optional(o.frame.weight, "frame", kFrame)
                               << optional(o.keypoint.weight, "keypoint", kKeypoint)
                               << optional(o.keypoint.weight, "keypoint agreement", kKeypointAgreement)
                               << optional(o.keypoint.spread_weight, "keypoint spread", kKeypointSpread)
                               << optional(o.keypoint.frame_weight, "keypoint frame", kKeypointFrame)
                               << optional(o.keypoint.frame_weight, "own pair first", kKeypointFrameTop1)
                               << optional(o.keypoint.frame_weight, "margin", kKeypointFrameMargin)
                               << optional(o.half_mean_weight, "half-mean place", kHalfMean)
                               << " cosine corresponding "
                               << window.Mean(kCosCorresponding) << " other " << window.Mean(kCosOther)
                               << " dense mass on the target " << window.Mean(kMassTarget) << ", on its frame "
                               << window.Mean(kMassTargetFrame) << " lr "
                               << LearningRate(o, step));
      window.Reset();
    }
    CheckpointAndValidate(o, step, save, validate);
  }
  FinishTraining(o, step, progress, *model, run.losses, save, validate, elapsed, &run.summary);
  return run.summary;
}

std::vector<SampledPair> SampleTrainingPairs(const TrainFeaturesOptions& o, long steps) {
  o.Check();
  const std::vector<View> views = LoadViews(o.datasets, o.model, ResolveThreads(o.threads), 0.0);
  if (o.focus_fraction > 0) CheckFocusConditions(views, o);
  const int grid_cols = o.model.input_width / o.model.stride;
  std::vector<SampledPair> out;
  for (long step = 0; step < steps; ++step) {
    Rng rng(DeriveSeed(o.seed, "train-step-" + std::to_string(step)));  // As TrainFeatures' loop.
    for (const Pair& p : SamplePairs(views, o, rng, grid_cols)) {
      const View& a = views[p.view_a];
      const View& b = views[p.view_b];
      out.push_back({a.dataset, a.traverse, a.camera, b.traverse, b.camera, p.frame_a, p.frame_b});
    }
  }
  return out;
}

}  // namespace janus::experiments
