#include "matcher/pipeline.h"

#include "matcher/learned_features.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/npz.h"
#include "core/progress.h"
#include "matcher/npz_features.h"
#include "matcher/parallel.h"

namespace fs = std::filesystem;

namespace janus {

TraverseSource TraverseSource::InDataset(std::filesystem::path dataset, std::string traverse, std::string camera) {
  TraverseSource s;
  s.dataset = std::move(dataset);
  s.traverse = std::move(traverse);
  s.camera = std::move(camera);
  return s;
}

std::string TraverseSource::Describe() const {
  if (is_seq2single()) return seq2single_root.string() + ":" + name;
  return dataset.string() + ":" + traverse + "/" + camera;
}

std::vector<std::string> Seq2SingleNames(const fs::path& root) {
  const fs::path dir = root / "kpDesc_C5Tensor";
  if (!fs::is_directory(dir))
    JANUS_INPUT_ERROR(root.string() << ": not a seq2single folder (kpDesc_C5Tensor/ is missing)");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

void LoadDepthFromMaps(LoadedTraverse* t, const std::function<cv::Mat(int)>& depth_of,
                       cv::Size expected, const LoadOptions& o, const std::string& what) {
  const int n = t->match.num_frames();
  t->match.keypoint_depth_m.assign(n, {});
  ParallelFor(n, o.threads, [&](long f) {
    t->match.keypoint_depth_m[f] = KeypointDepths(t->match.keypoints[f], depth_of(static_cast<int>(f)),
                                                  o.depth, what + " frame " + std::to_string(f), expected);
  });
}

}  // namespace

std::string TinyGridWarning(const TensorView& t, const std::string& what) {
  if (t.rows * t.cols >= kMinGridCells) return "";
  std::ostringstream s;
  s << what << ": the feature grid is only " << t.rows << "x" << t.cols << " cells (" << t.rows * t.cols
    << " < " << kMinGridCells << "), so the " << t.channels << " keypoints of a frame share at most "
    << t.rows * t.cols << " locations; the grid is (H / " << t.stride << ") x (W / " << t.stride
    << ") of the dataset's images: import them larger (janus import images --size WxH)";
  return s.str();
}

MatchTraverse MatchTraverseFromStore(const FeatureStore& store, const Dataset& dataset,
                                     const std::string& traverse, const std::string& camera,
                                     const std::string& name, int threads) {
  MatchTraverse t;
  t.name = name;
  for (int f = 0; f < store.num_frames(); ++f) t.tensors.push_back(store.Frame(f));
  ComputeAllKeypoints(&t, threads);
  t.dataset = &dataset;
  t.traverse = traverse;
  t.camera = camera;
  return t;
}

std::unique_ptr<LoadedTraverse> LoadTraverse(const TraverseSource& src, const LoadOptions& o) {
  auto t = std::make_unique<LoadedTraverse>();
  t->source = src;
  t->match.name = src.Describe();
  if (src.is_seq2single()) {
    std::string name = src.name;
    if (name.empty()) {
      const auto names = Seq2SingleNames(src.seq2single_root);
      if (names.size() != 1)
        JANUS_INPUT_ERROR(src.seq2single_root.string()
                          << ": holds " << names.size() << " traverses in kpDesc_C5Tensor/; name one");
      name = names[0];
      t->source.name = name;
      t->match.name = t->source.Describe();
    }
    NpzFeatureOptions no;
    no.folder = (src.seq2single_root / "kpDesc_C5Tensor" / name).string();
    NpzFeatureExtractor ex(no);
    t->owned.resize(ex.NumFrames());
    ParallelFor(ex.NumFrames(), o.threads, [&](long f) { t->owned[f] = ex.Load(static_cast<int>(f)); });
    for (const auto& x : t->owned) t->match.tensors.push_back(x.View());
    for (size_t f = 0; f < t->owned.size(); ++f)
      CheckSameShape(t->match.tensors[0], t->match.tensors[f], no.folder + "/" + Seq2SingleTensorName(f));
    ComputeAllKeypoints(&t->match, o.threads);
    if (!t->match.tensors.empty()) {
      const std::string w = TinyGridWarning(t->match.tensors[0], t->match.name);
      if (!w.empty()) {
        JANUS_LOG_WARN("{}", w);
        t->warnings.push_back(w);
      }
    }
    const fs::path gpath = src.seq2single_root / "imgGlobalDesc" / (name + ".npz");
    if (fs::exists(gpath)) {
      t->global = LoadGlobalDescriptors(gpath);
      if (t->global->rows.rows() != t->match.num_frames())
        JANUS_INPUT_ERROR(gpath.string() << ": " << t->global->rows.rows() << " descriptors for "
                                         << t->match.num_frames() << " tensors in " << no.folder);
    }
    const fs::path dpath = src.seq2single_root / "depthData" / (name + ".npz");
    if (o.load_depth && fs::exists(dpath)) {
      // The layout needs N x H x W float depth with N = frames, each map at least the
      // feature grid and within the image limits (core/io.h), checked on the header
      // before the data is inflated (a small zip bomb is refused unread). The layout
      // holds no image size, so a plausible but different H x W cannot be told from a
      // resize and is accepted (keypoints are scaled to the map).
      const TensorView& t0 = t->match.tensors[0];
      NpzLimits limits;
      limits.check_header = [&](const std::string&, const NpyArray& h) {
        if (h.shape.size() != 3 || h.shape[0] != t->match.num_frames())
          JANUS_INPUT_ERROR(dpath.string() << ": arr_0 must be N x H x W with N = "
                                           << t->match.num_frames() << " frames");
        if (h.dtype != "f4" && h.dtype != "f8")
          JANUS_INPUT_ERROR(dpath.string() << ": arr_0 has dtype " << h.dtype
                                           << ", expected float32 or float64 metres");
        if (h.shape[1] < t0.rows || h.shape[2] < t0.cols || h.shape[1] > kMaxImageSide ||
            h.shape[2] > kMaxImageSide || h.shape[1] * h.shape[2] > kMaxImagePixels)
          JANUS_INPUT_ERROR(dpath.string()
                            << ": depth maps are " << h.shape[2] << "x" << h.shape[1]
                            << " (W x H). Violated constraint: at least the feature grid "
                            << t0.cols << "x" << t0.rows << ", at most " << kMaxImageSide
                            << " a side and " << kMaxImagePixels << " pixels");
      };
      const NpyArray d = ReadNpzArray(dpath, "arr_0", limits);
      const int H = static_cast<int>(d.shape[1]), W = static_cast<int>(d.shape[2]);
      const std::vector<float> all = d.ToFloat();
      LoadDepthFromMaps(t.get(), [&](int f) {
        return cv::Mat(H, W, CV_32FC1, const_cast<float*>(all.data()) + static_cast<size_t>(f) * H * W);
      }, cv::Size(), o, dpath.string());
    }
    return t;
  }
  t->dataset = std::make_unique<Dataset>(Dataset::Open(src.dataset));
  const auto extractor = FeatureExtractor::Create(o.features);
  const fs::path root = o.store_root.empty() ? DefaultFeatureStoreRoot(*t->dataset) : o.store_root;
  const fs::path folder = ExtractTraverse(*t->dataset, src.traverse, src.camera, *extractor, root,
                                          o.overwrite_features);
  t->store = FeatureStore::Open(folder);
  t->match = MatchTraverseFromStore(*t->store, *t->dataset, src.traverse, src.camera,
                                    t->match.name, o.threads);
  if (!t->match.tensors.empty()) {
    const std::string w = TinyGridWarning(t->match.tensors[0], t->match.name);
    if (!w.empty()) {
      JANUS_LOG_WARN("{}", w);
      t->warnings.push_back(w);
    }
  }
  if (o.load_depth && t->dataset->HasDepth(src.traverse, src.camera)) {
    const MountedCamera cam = t->dataset->ReadCalib(src.traverse, src.camera);
    LoadDepthFromMaps(t.get(), [&](int f) { return t->dataset->ReadDepth(src.traverse, src.camera, f); },
                      cv::Size(cam.camera.width, cam.camera.height), o, t->match.name);
  }
  return t;
}

void PipelineOptions::Check() const {
  retrieval.Check();
  vlad.Check();
  JANUS_CHECK_OPTION(PipelineOptions, retrieved_list, retrieved_list >= 1);
}

PipelineResult RunPipeline(const LoadedTraverse& ref, const LoadedTraverse& query,
                           PlaceMatcher& matcher, const PipelineOptions& o, const Vlad* codebook) {
  o.Check();
  CheckCompatible(ref.match, query.match);
  PipelineResult out;
  GlobalDescriptors gr, gq;
  if (ref.global && query.global) {
    gr = *ref.global;
    gq = *query.global;
    out.global_source = "imported";
  } else if (o.learned) {
    const bool opposing = ref.match.dataset != nullptr && query.match.dataset != nullptr &&
                          CamerasLookOpposite(*ref.match.dataset, ref.match.traverse, ref.match.camera,
                                              *query.match.dataset, query.match.traverse, query.match.camera);
    gr = LearnedGlobalDescriptors(*o.learned, ref.match, o.threads);
    gq = LearnedGlobalDescriptors(*o.learned, query.match, o.threads, opposing);
    out.global_source = "learned";
  } else {
    const Vlad vlad = codebook ? *codebook : Vlad::Train(ref.match.tensors, o.vlad);
    gr = EncodeAll(vlad, ref.match.tensors);
    gq = EncodeAll(vlad, query.match.tensors);
    gr.source = ref.match.name + " (VLAD)";
    gq.source = query.match.name + " (VLAD)";
    out.global_source = "vlad";
  }
  if (gr.rows.rows() != ref.match.num_frames() || gq.rows.rows() != query.match.num_frames())
    JANUS_INPUT_ERROR("global descriptors do not cover every frame of " << ref.match.name << " / "
                                                                        << query.match.name);
  RetrievalOptions ro = o.retrieval;
  ro.top_n = std::max(o.retrieval.top_n, o.retrieved_list);
  const Retrieval deep = RetrieveTopN(gr, gq, ro);
  Retrieval top;
  top.top_n = std::min<int>(o.retrieval.top_n, deep.top_n);
  for (size_t q = 0; q < deep.candidates.size(); ++q) {
    top.candidates.emplace_back(deep.candidates[q].begin(), deep.candidates[q].begin() + top.top_n);
    top.distances.emplace_back(deep.distances[q].begin(), deep.distances[q].begin() + top.top_n);
    out.retrieved.emplace_back(deep.candidates[q].begin(),
                               deep.candidates[q].begin() + std::min<int>(o.retrieved_list, deep.candidates[q].size()));
  }
  MatchContext ctx{&ref.match, &query.match, &top, &gr, &gq};
  out.matches = MatchAll(matcher, ctx, o.threads);
  return out;
}

void ExportSeq2Single(const LoadedTraverse& t, const fs::path& root, const std::string& name,
                      const VladOptions& vlad_options, const Vlad* codebook) {
  const int n = t.match.num_frames();
  // seq2single's reference code takes a keypoint from every channel of a tensor.
  if (n > 0 && t.match.tensors[0].KeypointChannels() != t.match.tensors[0].channels)
    JANUS_INPUT_ERROR("export " << name << ": the tensors have " << t.match.tensors[0].channels << " channels of which only "
                                << t.match.tensors[0].KeypointChannels()
                                << " give keypoints (a learned model's cell_context_weight or cell_half_mean_weight), "
                                   "which seq2single's layout cannot express. Violated constraint: every channel a "
                                   "keypoint channel; export with a model without those keys (for instance --model "
                                   "models/janus-features-v7.yaml)");
  const fs::path kdir = root / "kpDesc_C5Tensor" / name;
  fs::create_directories(kdir);
  Progress progress("export " + name, n);
  ParallelFor(n, 0, [&](long f) {
    WriteSeq2SingleTensor(kdir / Seq2SingleTensorName(static_cast<int>(f)), t.match.tensors[f]);
    progress.Tick();
  });
  progress.Finish();
  const Vlad vlad = codebook ? *codebook : Vlad::Train(t.match.tensors, vlad_options);
  SaveGlobalDescriptors(root / "imgGlobalDesc" / (name + ".npz"), EncodeAll(vlad, t.match.tensors));
  if (t.dataset && t.dataset->HasDepth(t.source.traverse, t.source.camera)) {
    const MountedCamera cam = t.dataset->ReadCalib(t.source.traverse, t.source.camera);
    const int H = cam.camera.height, W = cam.camera.width;
    std::vector<float> all(static_cast<size_t>(n) * H * W);
    ParallelFor(n, 0, [&](long f) {
      const cv::Mat d = t.dataset->ReadDepth(t.source.traverse, t.source.camera, static_cast<int>(f));
      if (d.rows != H || d.cols != W)
        JANUS_INPUT_ERROR(t.dataset->DepthPath(t.source.traverse, t.source.camera, static_cast<int>(f)).string()
                          << ": depth map is " << d.cols << "x" << d.rows << ", calib says " << W << "x" << H);
      for (int y = 0; y < H; ++y)
        std::copy(d.ptr<float>(y), d.ptr<float>(y) + W, all.data() + (static_cast<size_t>(f) * H + y) * W);
    });
    WriteNpz(root / "depthData" / (name + ".npz"), {{"arr_0", NpyArray::FromFloat({n, H, W}, all.data())}}, true);
  }
}

}  // namespace janus
