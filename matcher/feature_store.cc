#include "matcher/feature_store.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <iomanip>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/rng.h"
#include "core/safe_path.h"
#include "matcher/feature_extractor.h"
#include "matcher/parallel.h"

namespace fs = std::filesystem;

namespace janus {

namespace {

std::string Hex(uint64_t h, int digits) {
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str().substr(0, digits);
}

std::string Sanitize(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s.empty() ? "dataset" : s;
}

}  // namespace

std::unique_ptr<FeatureStore> FeatureStore::Open(const fs::path& folder) {
  const fs::path hfile = folder / "header.yaml";
  const fs::path tfile = folder / "tensors.f32";
  std::unique_ptr<FeatureStore> s(new FeatureStore());
  s->folder_ = folder;
  YamlMap map(LoadYamlFile(hfile), hfile.string());
  FeatureStoreHeader& h = s->header_;
  RequireYamlFields(&map, &h);
  map.Get("keypoint_channels", &h.keypoint_channels);
  map.Get("extractor", &h.extractor);
  map.Get("config", &h.config);
  map.Get("source", &h.source);
  map.Finish();
  if (h.rows <= 0 || h.cols <= 0 || h.channels <= 0 || h.num_frames < 0)
    JANUS_INPUT_ERROR(hfile.string() << ": rows, cols, channels must be > 0 and num_frames >= 0");
  if (h.keypoint_channels < 0 || h.keypoint_channels > h.channels)
    JANUS_INPUT_ERROR(hfile.string() << ": key keypoint_channels is " << h.keypoint_channels
                                     << ". Violated constraint: 0 <= keypoint_channels <= channels (" << h.channels
                                     << "; 0 or absent: every channel)");
  const size_t expected = static_cast<size_t>(h.num_frames) * h.rows * h.cols * h.channels * 4;
  const int fd = ::open(tfile.c_str(), O_RDONLY);
  if (fd < 0) JANUS_INPUT_ERROR(tfile.string() << ": cannot open (" << std::strerror(errno) << ")");
  struct stat st;
  ::fstat(fd, &st);
  if (static_cast<size_t>(st.st_size) != expected) {
    ::close(fd);
    JANUS_INPUT_ERROR(tfile.string() << ": " << st.st_size << " bytes, expected " << expected
                                     << " (" << h.num_frames << " x " << h.rows << " x " << h.cols
                                     << " x " << h.channels << " float32); truncated?");
  }
  if (expected > 0) {
    void* p = ::mmap(nullptr, expected, PROT_READ, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      ::close(fd);
      JANUS_FAILURE(tfile.string() << ": mmap failed (" << std::strerror(errno) << ")");
    }
    s->data_ = static_cast<const float*>(p);
    s->bytes_ = expected;
  }
  ::close(fd);
  return s;
}

FeatureStore::~FeatureStore() {
  if (data_) ::munmap(const_cast<float*>(data_), bytes_);
}

TensorView FeatureStore::Frame(int f) const {
  JANUS_CHECK(f >= 0 && f < header_.num_frames);
  const size_t n = static_cast<size_t>(header_.rows) * header_.cols * header_.channels;
  return TensorView{data_ + n * f, header_.rows, header_.cols, header_.channels, header_.stride,
                    header_.keypoint_channels};
}

void WriteFeatureStore(const fs::path& folder, FeatureStoreHeader header,
                       const std::function<DenseTensor(int)>& frame) {
  fs::create_directories(folder);
  const int n = header.num_frames;
  Progress progress("features " + header.source, n);
  const int threads = ResolveThreads(0);
  const int batch = std::max(1, 2 * threads);
  WriteAtomicWith(folder / "tensors.f32", [&](const fs::path& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) JANUS_FAILURE(tmp.string() << ": cannot create (" << std::strerror(errno) << ")");
    try {
      for (int start = 0; start < n; start += batch) {
        const int end = std::min(n, start + batch);
        std::vector<DenseTensor> tensors(end - start);
        ParallelFor(end - start, threads, [&](long i) { tensors[i] = frame(start + static_cast<int>(i)); });
        for (int i = start; i < end; ++i) {
          const DenseTensor& t = tensors[i - start];
          if (i == 0 && header.rows == 0) {
            header.rows = t.rows;
            header.cols = t.cols;
            header.channels = t.channels;
            header.stride = t.stride;
            header.keypoint_channels = t.keypoint_channels == t.channels ? 0 : t.keypoint_channels;
          }
          if (t.rows != header.rows || t.cols != header.cols || t.channels != header.channels ||
              (t.keypoint_channels == t.channels ? 0 : t.keypoint_channels) != header.keypoint_channels)
            JANUS_INPUT_ERROR(header.source << " frame " << i << ": tensor " << ShapeString(t.View())
                                            << " differs from frame 0's " << header.rows << "x"
                                            << header.cols << "x" << header.channels
                                            << " (all frames must give the same grid; are the images the same size?)");
          if (std::fwrite(t.data.data(), 4, t.data.size(), f) != t.data.size())
            JANUS_FAILURE((folder / "tensors.f32").string()
                          << ": write failed (" << std::strerror(errno)
                          << "); not written, the temporary removed");
          progress.Tick();
        }
      }
    } catch (...) {
      std::fclose(f);
      throw;
    }
    if (std::fclose(f) != 0)
      JANUS_FAILURE((folder / "tensors.f32").string()
                    << ": write failed at close (" << std::strerror(errno)
                    << "); not written, the temporary removed");
  });
  progress.Finish();
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitYamlFields(e, header);
  if (header.keypoint_channels > 0) e << YAML::Key << "keypoint_channels" << YAML::Value << header.keypoint_channels;
  e << YAML::Key << "extractor" << YAML::Value << header.extractor;
  e << YAML::Key << "config" << YAML::Value << YAML::DoubleQuoted << header.config;
  e << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << header.source;
  e << YAML::EndMap;
  WriteFileAtomic(folder / "header.yaml", std::string(e.c_str()) + "\n");
}

fs::path DefaultFeatureStoreRoot(const Dataset& dataset) {
  // cache/ (or cache/features) symlinked out of the dataset is refused: the store is
  // written there.
  const fs::path root = dataset.root() / "cache" / "features";
  CheckInside(dataset.root(), root, "the feature cache (cache/features)");
  return root;
}

fs::path FeatureStoreFolder(const fs::path& store_root, const Dataset& dataset,
                            const std::string& traverse, const std::string& camera,
                            const FeatureExtractor& extractor) {
  CheckSafeName(traverse, (dataset.root() / "dataset.yaml").string(), "traverse name");
  CheckSafeName(camera, (dataset.root() / traverse / "traverse.yaml").string(), "camera name");
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(dataset.root(), ec);
  if (ec) canon = dataset.root();
  const uint64_t dkey = HashString(ReadFile(dataset.root() / "dataset.yaml"), HashString(canon.string()));
  const std::string dname = Sanitize(dataset.info().name.empty() ? canon.filename().string() : dataset.info().name);
  const fs::path folder = store_root / (dname + "-" + Hex(dkey, 8)) / traverse / camera /
                          (extractor.Name() + "-" + Hex(HashString(extractor.ConfigString()), 16));
  // A symlink inside the store (a dataset, traverse or camera folder) may not take the
  // tensors out of it.
  CheckInside(store_root, folder, "the feature store folder");
  return folder;
}

fs::path ExtractTraverse(const Dataset& dataset, const std::string& traverse,
                         const std::string& camera, const FeatureExtractor& extractor,
                         const fs::path& store_root, bool overwrite) {
  const fs::path folder = FeatureStoreFolder(store_root, dataset, traverse, camera, extractor);
  if (!overwrite && fs::exists(folder / "header.yaml") && fs::exists(folder / "tensors.f32")) {
    FeatureStore::Open(folder);  // validates
    return folder;
  }
  const TraverseInfo info = dataset.ReadTraverse(traverse);
  if (std::find(info.cameras.begin(), info.cameras.end(), camera) == info.cameras.end())
    JANUS_INPUT_ERROR((dataset.root() / traverse / "traverse.yaml").string()
                      << ": traverse '" << traverse << "' has no camera '" << camera << "'");
  const PrecomputedTensors* precomputed = extractor.Capabilities().precomputed;
  if (!precomputed) {
    // traverse.yaml's num_frames must match the frames on disk (more frames than declared
    // were silently ignored; fewer fail at the first missing frame).
    const fs::path rgb = dataset.root() / traverse / camera / "rgb";
    int on_disk = 0;
    std::error_code ec;
    for (fs::directory_iterator it(rgb, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".png" && it->path().filename().string()[0] != '.') ++on_disk;
    if (on_disk != info.num_frames)
      JANUS_INPUT_ERROR((dataset.root() / traverse / "traverse.yaml").string()
                        << ": key 'num_frames': " << info.num_frames << ", but " << rgb.string()
                        << " holds " << on_disk
                        << " frames. Violated constraint: num_frames = the frames on disk");
  }
  FeatureStoreHeader h;
  h.num_frames = precomputed ? precomputed->NumFrames() : info.num_frames;
  h.extractor = extractor.Name();
  h.config = extractor.ConfigString();
  h.source = dataset.root().string() + ":" + traverse + "/" + camera;
  WriteFeatureStore(folder, h, [&](int f) {
    if (precomputed) return precomputed->Load(f);
    return extractor.Extract(dataset.ReadRgb(traverse, camera, f));
  });
  return folder;
}

}  // namespace janus
