// A network trained in simulation (`janus train features`, docs/learning.md): a fully
// convolutional feature tensor (rows x cols x C at stride 16, the paper's conv5 role) and a
// global descriptor head (GeM pooling + linear + L2, the NetVLAD role) on the same tensor.
//
// A model is two files side by side: <name>.yaml describes it (architecture, input size and
// normalisation, stride, channels, heads, how it was trained, the weights' size and hash) and
// <name>.pt holds the weights (libtorch archive). Loading checks the description, the size
// and hash of the weights and every parameter's shape: a truncated, stale or mismatched file
// is an InputError naming the file, never a silent misuse.
//
// This header is free of libtorch; matcher/learned_net.h has the torch module.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "matcher/dense_tensor.h"
#include "matcher/torch_model.h"

namespace janus {

class YamlMap;

struct LearnedModelInfo : ModelProvenance {
  std::string architecture = "janus-fcn-v1";    // The only architecture so far.
  int input_width = 320;                        // Images are resized to this before the net.
  int input_height = 240;
  std::vector<double> mean = {0.485, 0.456, 0.406};  // RGB mean of [0, 1] pixels.
  std::vector<double> std = {0.229, 0.224, 0.225};   // RGB standard deviation.
  std::vector<int> widths = {16, 32, 96, 192};       // Channels of the four stride-2 stages.
  int channels = 256;                           // Output tensor channels C.
  int stride = 16;                              // Input pixels per output cell (fixed by 4 stages).
  int global_dims = 256;                        // Global descriptor length.
  // Where the global descriptor comes from:
  //  "tensor_mean"  the mean of the dense tensor's L2-normalised cells, standardised,
  //                 projected, L2 (janus-features-v1);
  //  "image_halves" a small convolutional branch of its own on the image (at half the input
  //                 resolution, stride 32 in input pixels): per cell an
  //                 L2-normalised descriptor and a learned weight, pooled (weighted mean) over
  //                 the left and over the right half of the image; the descriptor is
  //                 [left, right] / sqrt(2), global_dims / 2 each. A view from the opposite
  //                 direction sees the street's left side on its right, so the query's halves
  //                 are exchanged when its camera looks the other way than the reference's
  //                 (LearnedGlobalDescriptors).
  //  "facade_colour" a small convolutional branch of its own on the image (half the input
  //                 resolution, three stride-2 stages and two dilated ones: a cell grid of
  //                 stride 16 in input pixels) predicts per cell the probability that it
  //                 shows a building facade closer than the training's attention depth
  //                 (trained with binary cross-entropy on GT labels and depth,
  //                 --attention-weight); the descriptor is, per image half, the
  //                 hue-saturation histogram (16 hue x 4 saturation bins) of the
  //                 half-resolution image's pixels weighted by that probability (bilinear
  //                 between cells), square-rooted (Hellinger), [left, right] / sqrt(2):
  //                 global_dims 128. Halves exchanged as for image_halves. The colours of
  //                 the near facades, left and right, are what identify a place across
  //                 opposing views (docs/learning.md); the network learns where they are.
  std::string global_head = "tensor_mean";
  // facade_colour: the share of the descriptor's similarity that comes from a tensor_mean head
  // of the same model (the dense tensor's mean, standardised, projected: janus-features-v1's
  // head), the rest from the colours: the descriptor is [sqrt(1 - w) colour (128),
  // sqrt(w) tensor_mean (global_dims - 128)], so the cosine of two is
  // (1 - w) cos(colour) + w cos(tensor_mean). 0 = colours only (global_dims 128). The colours
  // identify a place by day, the tensor holds up better at night (docs/learning.md).
  double global_tensor_weight = 0;
  // facade_colour with a global_tensor_weight: an image whose mean luminance (Rec. 601, 0-1) is
  // below this has no colour part (zeros), so its ranking is the tensor_mean head's alone: under
  // street lights the colours of the facades tell no place (docs/learning.md). An inference-time
  // key of the YAML; 0 = off.
  double colour_min_luminance = 0;
  // facade_colour: how the pixels' colours are corrected for the light's colour before their
  // hue and saturation are binned:
  //  "none"       as rendered (or photographed);
  //  "grey_world" each channel scaled so that the image's mean is grey (the grey-world
  //               assumption: a low sun's orange cast or a sodium lamp's tint moves every hue
  //               of the image the same way, and the scale undoes it). An inference-time key
  //               of the YAML; a branch trained with the attention loss alone never saw the
  //               colours, one trained with the place loss saw them unbalanced.
  std::string colour_balance = "none";
  // The dense tensor the matcher sees: each cell's descriptor replaced by the mean of the
  // descriptors of the k x k cells around it (odd k; cells beyond the border are left out of
  // the mean). 1 = the network's own cells. A mean over neighbouring cells puts more
  // channels' argmax keypoints on the same surface in two views (docs/learning.md). The global
  // head still reads the network's own cells, so only models whose global descriptor comes
  // from the image (image_halves, facade_colour) may set it. An inference-time key of the
  // YAML: training sees the network's own cells.
  int descriptor_pooling = 1;
  // facade_colour: each cell's descriptor extended by the colours of its own image half, the
  // near-facade hue-saturation histogram of the branch (64 bins, Hellinger), so that the cosine
  // of two cells is (1 - w) cos(cells) + w Bhattacharyya(their halves' colours). Opposing views
  // show a facade in opposite halves, so a surface's cell is compared with the colours of the
  // half that shows the same buildings in the other view. The 64 channels extend the keypoints'
  // descriptors and are no keypoints themselves (TensorView::keypoint_channels = channels). An
  // image darker than colour_min_luminance has no colour part. An inference-time key of the
  // YAML; 0 = off (docs/learning.md).
  double cell_context_weight = 0;
  // Each cell's descriptor extended (after any cell_context_weight colours) by the mean of its
  // own image half's cells: each of the half's cells L2-normalised, their mean L2-normalised, so
  // that the cosine of two cells is (1 - w - v) cos(cells) + w Bhattacharyya(colours) + v
  // cos(their halves' mean cells), w = cell_context_weight, v this. As for the colours, opposing
  // views show a facade in opposite halves, and a keypoint is compared together with what the
  // rest of its half shows; unlike them it holds at night too. Any global head (the global
  // descriptor still reads the network's cells); keypoints as for cell_context_weight. An
  // inference-time key of the YAML; 0 = off (docs/learning.md).
  double cell_half_mean_weight = 0;
  // facade_colour: the share of the global descriptor's similarity that comes from the means of
  // the image halves' cells (each of a half's cells L2-normalised, their mean L2-normalised, as
  // for cell_half_mean_weight), appended after the colours and the tensor_mean part:
  // [sqrt(1 - h) (colour, tensor_mean), sqrt(h) [left mean, right mean] / sqrt(2)], 2 x channels
  // values more, exchanged across opposing views like the colours. An image darker than
  // colour_min_luminance is described by its half means alone ([0, [left, right] / sqrt(2)]):
  // under street lights they rank places better than the colours or the tensor_mean head
  // (docs/learning.md). An inference-time key of the YAML; 0 = off.
  double global_half_mean_weight = 0;
  // facade_colour: a VLAD of each image half's cells (`janus train vlad`, docs/learning.md; as
  // AnyLoc aggregates dense features): each of a half's cells L2-normalised, soft-assigned to the
  // cell_vlad_clusters centres (softmax of cell_vlad_temperature x cosine), the assigned residuals
  // summed per centre and each sum L2-normalised (intra-normalisation, so no single kind of cell,
  // sky or snow, dominates), the half's K x channels values L2-normalised; [left, right] /
  // sqrt(2), exchanged across opposing views like the half means, appended after them, scaled
  // by cell_vlad_scale, or by cell_vlad_dark_scale for an image darker than
  // colour_min_luminance, and the whole descriptor then L2-normalised. So two bright images
  // compare mostly by the rest (weight 1 against scale^2), a dark query against a bright
  // reference by scale x dark_scale more. The file (a bare name beside the YAML) holds the
  // centres, K x channels float32 little-endian, each of unit length; cell_vlad_id is its
  // "<bytes>:<fnv1a64 hex>". "" = none.
  std::string cell_vlad;
  std::string cell_vlad_id;
  int cell_vlad_clusters = 0;
  double cell_vlad_temperature = 0;
  double cell_vlad_scale = 0;
  double cell_vlad_dark_scale = 0;
  ModelProvenance vlad_training;  // The YAML's `vlad_training:`.
  bool HasCellVlad() const { return !cell_vlad.empty(); }
  int CellVladDims() const { return HasCellVlad() ? 2 * cell_vlad_clusters * channels : 0; }
  // Each cell's descriptor extended (after its colours and half mean) by a projection of its own
  // image half's cell VLAD (`janus train vlad-projection`, docs/learning.md): the half's VLAD as
  // above (unit length), minus cell_vlad_projection's mean, times its cell_vlad_projection_dims
  // principal axes, L2-normalised. The cosine of two cells is then
  // [(1 - w - v) cos(cells) + w Bhattacharyya(colours) + v cos(half means) + u cos(projected
  // VLADs)] / (1 + u), u this weight, w and v as above: every keypoint is compared together with
  // what kinds of cells its half holds and how they differ from their centres. For every image, by
  // day and at night (the VLAD reads the network's cells). Needs a cell VLAD; keypoints as for
  // cell_context_weight. The file (a bare name beside the YAML) holds the mean (K x channels
  // float32) then the axes (dims rows of as many), little-endian; cell_vlad_projection_id is its
  // "<bytes>:<fnv1a64 hex>". 0 and "" = off.
  double cell_vlad_context_weight = 0;
  std::string cell_vlad_projection;
  int cell_vlad_projection_dims = 0;
  ModelProvenance vlad_projection_training;  // The YAML's `vlad_projection_training:`.
  bool HasVladContext() const { return cell_vlad_context_weight > 0; }
  // A condition gate (`janus train gate`, docs/learning.md): a logistic regression on an image's
  // ImageConditionFeatures (standardised by gate_mean and gate_std, then gate_weights and
  // gate_bias) that says whether an image shows gate_condition (e.g. dawn_winter). The global
  // descriptor of a bright image the gate fires on (probability above 0.5) has each of its
  // blocks (GlobalBlocks: the colour and tensor_mean part, the half means, each half's and
  // centre's VLAD residuals) multiplied by its gate_block_weights entry and is then
  // L2-normalised: against an image the gate does not fire on, its cosine is then the
  // weighted sum of the blocks' similarities that the gate's training fitted for that
  // condition. Needs a cell VLAD and global_half_mean_weight. "" = none.
  std::string gate_condition;
  std::vector<double> gate_mean, gate_std, gate_weights;  // kConditionFeatures values each.
  double gate_bias = 0;
  std::vector<double> gate_block_weights;  // One per GlobalBlocks() entry.
  ModelProvenance gate_training;           // The YAML's `gate_training:`.
  bool HasGate() const { return !gate_condition.empty(); }
  // The blocks of the global descriptor as {offset, length}: [0, global_dims), the half means
  // (2 x channels) with global_half_mean_weight, then each half's and centre's VLAD residuals
  // (channels each) with a cell VLAD.
  std::vector<std::pair<int, int>> GlobalBlocks() const;
  // The global descriptor's length: global_dims, plus 2 x channels with global_half_mean_weight,
  // plus CellVladDims().
  int GlobalDescriptorDims() const {
    return global_dims + (global_half_mean_weight > 0 ? 2 * channels : 0) + CellVladDims();
  }
  // A learned whitening of the global descriptor g (`janus train whitening`, docs/learning.md;
  // Radenovic et al., TPAMI 2019): a mean m and a projection P fitted on cross-view positives of
  // worlds the network never trained on. The descriptor retrieval ranks with is
  // [sqrt(1 - a) g, sqrt(a) unit(P (g - m))], a = global_whitening_weight, so that the cosine of
  // two is (1 - a) cos(g) + a cos(whitened); an image darker than colour_min_luminance keeps
  // [g, 0], so a dark image ranks by g alone (the whitening costs night retrieval, measured).
  // g is taken after any exchange of halves. The file (a bare name beside the YAML) holds m
  // (GlobalDescriptorDims() floats) then P (global_whitening_dims rows of as many), float32
  // little-endian; global_whitening_id is its "<bytes>:<fnv1a64 hex>". "" = no whitening.
  std::string global_whitening;
  std::string global_whitening_id;
  int global_whitening_dims = 0;
  double global_whitening_weight = 0;
  // How the whitening was fitted (the YAML's `whitening_training:`; `training:` stays the
  // network's).
  ModelProvenance whitening_training;
  bool HasWhitening() const { return !global_whitening.empty(); }
  // The length of the descriptor retrieval ranks with: GlobalDescriptorDims(), plus
  // global_whitening_dims with a whitening.
  int RetrievalDims() const { return GlobalDescriptorDims() + (HasWhitening() ? global_whitening_dims : 0); }
  // True when the matcher's cells carry channels after the network's (cell_context_weight,
  // cell_half_mean_weight), which describe the keypoints but are no keypoints themselves.
  bool HasCellContext() const {
    return cell_context_weight > 0 || cell_half_mean_weight > 0 || cell_vlad_context_weight > 0;
  }
  std::vector<int> global_widths = {16, 32, 64, 128};  // image_halves, facade_colour: the branch's stage widths.
  // image_halves: how the per-cell descriptor is centred before its L2 norm:
  //  "instance"     standardised per channel over the image's own cells (the first branch):
  //                 the image's mean is removed, so the halves keep only how they differ;
  //  "running_mean" the running mean of the training batches is subtracted (a buffer,
  //                 updated in training, fixed at inference): what every image shares goes,
  //                 each image's own colour and content stay.
  std::string global_cell_norm = "instance";
  void Check() const;
  // True when the global descriptor is computed from the image by a branch of its own
  // (image_halves, facade_colour), whose halves are exchanged across opposing views.
  bool GlobalFromImage() const { return global_head != "tensor_mean"; }
  // How many leading dimensions of the global descriptor are [left half, right half] (what is
  // exchanged across opposing views): global_dims for image_halves, the 128 colour bins for
  // facade_colour, 0 for tensor_mean.
  int HalvesDims() const;
  // Parameters and buffers of the network this describes (what its weights file holds, 4
  // bytes each and more); for a checked info it is at most about 1.9e8.
  int64_t NumValues() const;
};

// What a condition gate reads of an image (CV_8UC3 BGR or CV_8UC1), kConditionFeatures values:
// the mean blue, green and red (of [0, 1]), the standard deviation of the mean of the three,
// the same four over the image's top third (rows below rows / 3), the mean HSV saturation
// (of [0, 1]) of the whole image and of its top third. In double, deterministic.
constexpr int kConditionFeatures = 10;
std::vector<double> ImageConditionFeatures(const cv::Mat& image);

// "<bytes>:<fnv1a64 hex>" of a weights file's contents: the model YAML's `weights_id`.
std::string LearnedWeightsId(const std::string& bytes);

class LearnedNetHolder;  // Owns the torch module (learned_net.h).

class LearnedModel : public TorchModelFile<LearnedModelInfo, LearnedNetHolder> {
 public:
  ~LearnedModel();
  // Create (freshly initialised, seeded), Load, Save: as matcher/torch_model.h says.
  static std::unique_ptr<LearnedModel> Create(const LearnedModelInfo& info, uint64_t seed);
  static std::unique_ptr<LearnedModel> Load(const std::filesystem::path& yaml_path);
  void Save(const std::filesystem::path& yaml_path) const;

  // Dense tensor of an image (CV_8UC3 BGR or CV_8UC1). Thread-safe (inference only);
  // deterministic: libtorch runs it on one intra-op thread per call, callers parallelise
  // over frames.
  DenseTensor Extract(const cv::Mat& image) const;
  // True when the global descriptor is computed from the image (global_head image_halves or
  // facade_colour), false when from the dense tensor (tensor_mean).
  bool GlobalFromImage() const { return info_.GlobalFromImage(); }
  // Global descriptor (L2-normalised, info().GlobalDescriptorDims() long) of a tensor from Extract
  // (tensor_mean models; InputError for image_halves ones).
  std::vector<float> Global(const TensorView& tensor) const;
  // Global descriptor of an image (image_halves, facade_colour models; InputError for
  // tensor_mean ones).
  // Thread-safe and deterministic like Extract.
  // With a global_tensor_weight the tensor_mean part needs the image's dense tensor: `tensor`
  // when given (Extract of the same image: the result is identical), else computed here; with
  // a descriptor_pooling it is always computed here (the head reads the unpooled cells).
  std::vector<float> GlobalOfImage(const cv::Mat& image, const TensorView* tensor = nullptr) const;
  // Exchanges the left and right halves of a global descriptor in place (its first
  // info().HalvesDims() values, and the half means of a global_half_mean_weight): what a view
  // from the opposite direction would give for the same place. `descriptor` holds
  // info().GlobalDescriptorDims() values; a no-op for tensor_mean models.
  void ExchangeHalves(float* descriptor) const;
  // True when `image` is darker than info().colour_min_luminance (never without the key).
  bool TooDark(const cv::Mat& image) const;
  // The condition gate's probability that `image` shows info().gate_condition (0 without a gate).
  double GateProbability(const cv::Mat& image) const;
  // True when the gate fires on `image`: a gate, a probability above 0.5 and not TooDark.
  bool GateFires(const cv::Mat& image) const;
  // Gives the model a condition gate (LearnedModelInfo::gate_condition and the keys after it).
  // InputError for lengths that do not fit, non-finite values, a std of 0 or below, negative
  // block weights, or a model without a cell VLAD.
  void SetGate(const std::string& condition, std::vector<double> mean, std::vector<double> std,
               std::vector<double> weights, double bias, std::vector<double> block_weights,
               const ModelProvenance& provenance);
  // The descriptor retrieval ranks with (info().RetrievalDims() long) from a global descriptor
  // `g` (GlobalOfImage or Global, after any ExchangeHalves) of an image that is `dark` or not:
  // `g` itself without a whitening, else as LearnedModelInfo::global_whitening says.
  std::vector<float> RetrievalDescriptor(std::vector<float> g, bool dark) const;
  // Gives the model a whitening (mean: GlobalDescriptorDims() values, projection: `dims` rows of
  // as many, row-major) with weight a, recorded with `provenance`; Save writes it beside the
  // YAML. InputError for sizes that do not fit, a weight outside (0, 1) or a non-finite value.
  void SetWhitening(std::vector<float> mean, std::vector<float> projection, int dims, double weight,
                    const ModelProvenance& provenance);
  const std::vector<float>& whitening_mean() const { return whitening_mean_; }
  const std::vector<float>& whitening_projection() const { return whitening_projection_; }
  // Gives the model a cell VLAD (LearnedModelInfo::cell_vlad): `centres` K x channels,
  // row-major, each row of unit length; Save writes them beside the YAML. InputError for sizes
  // that do not fit, a non-unit or non-finite centre, or parameters out of range.
  void SetCellVlad(std::vector<float> centres, int clusters, double temperature, double scale, double dark_scale,
                   const ModelProvenance& provenance);
  const std::vector<float>& vlad_centres() const { return vlad_centres_; }
  // The cell VLAD of each half of a tensor's network cells (its first info().channels, any
  // context after them ignored): [left, right], each K x channels values of unit length (zeros for
  // a half without cells). InputError without a cell VLAD.
  std::vector<float> HalfCellVlads(const TensorView& tensor) const;
  // Gives the model a VLAD context (LearnedModelInfo::cell_vlad_context_weight): `mean` K x
  // channels values, `axes` dims rows of as many, each row of unit length; Save writes them beside
  // the YAML. InputError for sizes that do not fit, a non-finite value, a weight outside (0, 1] or
  // a model without a cell VLAD.
  void SetVladProjection(std::vector<float> mean, std::vector<float> axes, int dims, double weight,
                         const ModelProvenance& provenance);
  const std::vector<float>& vlad_projection() const { return vlad_projection_; }  // mean, then axes.
  // Writes the YAML (and any whitening) naming the weights this model was loaded from or last
  // saved to, copied beside `yaml_path` when they lie elsewhere: a model that differs from
  // another in its YAML keys only shares its weights file (janus train whitening). A model
  // never saved is saved as Save does.
  void SaveBesideWeights(const std::filesystem::path& yaml_path) const;

 private:
  LearnedModel() = default;
  // Reads and checks the whitening file the YAML of `map` names (Load).
  void ReadWhitening(YamlMap& map, const std::filesystem::path& yaml_path, const std::string& whitening_id);
  void ReadCellVlad(YamlMap& map, const std::filesystem::path& yaml_path, const std::string& vlad_id);
  void ReadVladProjection(YamlMap& map, const std::filesystem::path& yaml_path, const std::string& projection_id);
  // The YAML naming the weights file `weights` (beside it), and the whitening file.
  void WriteDescription(const std::filesystem::path& yaml_path, const std::filesystem::path& weights) const;
  std::filesystem::path weights_path_;  // Where the weights were loaded from or saved to.
  std::vector<float> whitening_mean_, whitening_projection_;
  std::vector<float> vlad_centres_;
  std::vector<float> vlad_projection_;  // K x channels mean, then dims x (K x channels) axes.
  // The tensor_mean head on a tensor from Extract (whatever global_head says).
  std::vector<float> TensorMean(const TensorView& tensor) const;
};

}  // namespace janus
