#include "experiments/stages.h"

#include <sstream>

#include "core/error.h"
#include "core/io.h"
#include "core/progress.h"
#include "core/safe_path.h"
#include "matcher/depth/depth_source.h"
#include "matcher/keypoints.h"
#include "matcher/parallel.h"

namespace fs = std::filesystem;

namespace janus::experiments {

StageCache DatasetStageCache(const Dataset& dataset) {
  const fs::path dir = dataset.root() / "cache" / "stages";
  CheckInside(dataset.root(), dir, "the stage cache (cache/stages)");
  return StageCache(dir);
}

std::vector<TensorView> StoredFeatures::Frames() const {
  std::vector<TensorView> frames;
  for (int f = 0; f < store->num_frames(); ++f) frames.push_back(store->Frame(f));
  return frames;
}

StoredFeatures FeaturesStage(const Dataset& dataset, const TraverseCamera& tc, const FeatureExtractor& extractor,
                             const fs::path& store_root) {
  StoredFeatures out;
  out.folder = ExtractTraverse(dataset, tc.traverse, tc.camera, extractor, store_root);
  out.store = FeatureStore::Open(out.folder);
  return out;
}

std::string VladStageKey(const fs::path& ref_store, const VladOptions& vlad) {
  return "vlad;store=" + ref_store.string() + ";" + vlad.ConfigString();
}

std::string GlobalStageKey(const fs::path& store, const std::string& retrieval_key, bool halves_exchanged) {
  return "global;store=" + store.string() + ";vlad=" + retrieval_key + (halves_exchanged ? ";halves_exchanged" : "");
}

Vlad VladStage(StageCache& cache, const fs::path& ref_store, const std::vector<TensorView>& ref_tensors,
               const VladOptions& vlad, std::string* retrieval_key) {
  *retrieval_key = VladStageKey(ref_store, vlad);
  const fs::path entry = cache.GetOrBuild("vlad", *retrieval_key, [&](const fs::path& tmp) {
    Vlad::Train(ref_tensors, vlad).Save(tmp / "vlad.npz");
  });
  return Vlad::Load(entry / "vlad.npz", vlad);
}

GlobalDescriptors GlobalStage(StageCache& cache, const fs::path& store, const std::string& retrieval_key,
                              bool halves_exchanged, const std::function<GlobalDescriptors()>& encode) {
  const fs::path entry = cache.GetOrBuild("global", GlobalStageKey(store, retrieval_key, halves_exchanged),
                                          [&](const fs::path& tmp) { SaveGlobalDescriptors(tmp / "global.npz", encode()); });
  return LoadGlobalDescriptors(entry / "global.npz");
}

std::string KeypointDepthStageKey(const fs::path& ref_store, const NamedDepthSource& source,
                                  bool sample_cell_centre) {
  return "kpdepth;store=" + ref_store.string() + ";source=" + source.options.Describe() +
         ";cell_centre=" + std::to_string(sample_cell_centre);
}

std::vector<std::vector<float>> KeypointDepthStage(StageCache& cache, const fs::path& ref_store,
                                                   const NamedDepthSource& source, bool sample_cell_centre,
                                                   const Dataset& dataset, const TraverseCamera& reference,
                                                   const MatchTraverse& ref, const MountedCamera& ref_calib,
                                                   int threads) {
  const int F = ref.num_frames();
  const int C = ref.tensors.empty() ? 0 : ref.tensors[0].KeypointChannels();  // Keypoints per frame.
  const fs::path entry = cache.GetOrBuild(
      "kpdepth", KeypointDepthStageKey(ref_store, source, sample_cell_centre), [&](const fs::path& tmp) {
        auto depth_source = DepthSource::Create(source.options);
        depth_source->Validate(dataset, reference.traverse, reference.camera);
        std::vector<float> table(static_cast<size_t>(F) * C, 0.f);
        KeypointDepthOptions kopt;
        kopt.sample_cell_centre = sample_cell_centre;
        Progress progress("depth " + source.name, F);
        ParallelFor(F, threads, [&](long f) {
          const cv::Mat depth = depth_source->Depth(dataset, reference.traverse, reference.camera, f);
          const auto d = KeypointDepths(ref.keypoints[f], depth, kopt,
                                        dataset.DepthPath(reference.traverse, reference.camera, f).string(),
                                        cv::Size(ref_calib.camera.width, ref_calib.camera.height));
          std::copy(d.begin(), d.end(), table.begin() + static_cast<size_t>(f) * C);
          progress.Tick();
        });
        WriteFloatArray(tmp / "depth.f32", {static_cast<size_t>(F), static_cast<size_t>(C)}, table);
      });
  std::vector<size_t> shape;
  const std::vector<float> table = ReadFloatArray(entry / "depth.f32", &shape);
  std::vector<std::vector<float>> out(F);
  for (int f = 0; f < F; ++f)
    out[f].assign(table.begin() + static_cast<size_t>(f) * C, table.begin() + static_cast<size_t>(f + 1) * C);
  return out;
}

std::string DistancesStageKey(const fs::path& ref_store, const fs::path& query_store,
                              const std::string& retrieval_key, int top_n, const WindowSpec& windows) {
  std::ostringstream key;
  key << "dist;ref=" << ref_store.string() << ";query=" << query_store.string() << ";vlad=" << retrieval_key
      << ";top_n=" << top_n << ";max_l=" << windows.max_seq_len << ";skips=";
  for (int s : windows.frame_skips) key << s << ",";
  // The frames a window covers; the default adds nothing, so existing keys stay valid.
  if (windows.anchor != SequenceAnchor::kCentre) key << ";anchor=" << SequenceAnchorName(windows.anchor);
  return key.str();
}

std::vector<QueryDistances> DistancesStage(StageCache& cache, const fs::path& ref_store, const fs::path& query_store,
                                           const std::string& retrieval_key, int top_n, const WindowSpec& windows,
                                           const MatchTraverse& ref, const MatchTraverse& query,
                                           const Retrieval& retrieval, int threads) {
  const int Q = query.num_frames();
  const fs::path entry = cache.GetOrBuild(
      "dist", DistancesStageKey(ref_store, query_store, retrieval_key, top_n, windows), [&](const fs::path& tmp) {
        std::vector<QueryDistances> all(Q);
        Progress progress("distances", Q);
        ParallelFor(Q, threads, [&](long q) {
          all[q] = ComputeDistances(ref, query, static_cast<int>(q), retrieval.candidates[q], windows);
          progress.Tick();
        });
        // CSR layout: per query, candidates and frames (ints), dist (floats).
        std::vector<int> header, ints;
        std::vector<float> floats;
        for (const auto& qd : all) {
          header.push_back(static_cast<int>(qd.candidates.size()));
          header.push_back(static_cast<int>(qd.frames.size()));
          header.push_back(qd.channels);
          ints.insert(ints.end(), qd.candidates.begin(), qd.candidates.end());
          ints.insert(ints.end(), qd.frames.begin(), qd.frames.end());
          floats.insert(floats.end(), qd.dist.begin(), qd.dist.end());
        }
        WriteIntArray(tmp / "header.i32", {header.size()}, header);
        WriteIntArray(tmp / "index.i32", {ints.size()}, ints);
        WriteFloatArray(tmp / "dist.f32", {floats.size()}, floats);
      });
  std::vector<size_t> shape;
  const auto header = ReadIntArray(entry / "header.i32", &shape);
  const auto ints = ReadIntArray(entry / "index.i32", &shape);
  const auto floats = ReadFloatArray(entry / "dist.f32", &shape);
  if (header.size() != static_cast<size_t>(3 * Q))
    JANUS_FAILURE(entry.string() << ": cached distances do not match the query traverse");
  std::vector<QueryDistances> all(Q);
  size_t pi = 0, pf = 0;
  for (int q = 0; q < Q; ++q) {
    QueryDistances& qd = all[q];
    qd.query = q;
    const int n = header[3 * q], nf = header[3 * q + 1];
    qd.channels = header[3 * q + 2];
    qd.candidates.assign(ints.begin() + pi, ints.begin() + pi + n);
    pi += n;
    qd.frames.assign(ints.begin() + pi, ints.begin() + pi + nf);
    pi += nf;
    const size_t nd = static_cast<size_t>(nf) * qd.channels;
    qd.dist.assign(floats.begin() + pf, floats.begin() + pf + nd);
    pf += nd;
  }
  return all;
}

}  // namespace janus::experiments
