#include "importers/image_folders.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "analysis/ground_truth.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/progress.h"
#include "importers/import_util.h"
#include "matcher/pipeline.h"

namespace fs = std::filesystem;

namespace janus::importers {

namespace {

FrameNames NamesOf(const std::vector<fs::path>& files) {
  FrameNames n;
  n.num_frames = static_cast<int>(files.size());
  for (const auto& f : files) n.files.push_back(f.filename().string());
  return n;
}

cv::Size ParseSize(const std::string& size) {
  int w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0 || w > kMaxImageSide ||
      h > kMaxImageSide)
    JANUS_INPUT_ERROR("--size '" << size << "': expected WxH with positive integers up to " << kMaxImageSide
                                 << ", e.g. 640x480");
  return {w, h};
}

}  // namespace

std::string ImportImageFolders(const ImageFoldersImport& im) {
  if (im.gt_same_index && !im.gt_csv.empty())
    JANUS_INPUT_ERROR("janus import images: give one of --gt FILE and --gt-same-index, not both");
  if (!im.gt_same_index && im.gt_csv.empty())
    JANUS_INPUT_ERROR("janus import images: give --gt FILE (query,ref[,ref...] rows) or --gt-same-index");
  cv::Size target;
  if (!im.size.empty()) target = ParseSize(im.size);
  const fs::path& src = im.source;
  const fs::path& out = im.output;
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    JANUS_INPUT_ERROR(out.string() << ": output exists and is not an empty folder (remove it or choose another -o)");
  const auto ref = ListImages(src / "ref"), query = ListImages(src / "query");
  GroundTruth gt;
  gt.correct.assign(query.size(), {});
  if (im.gt_same_index) {
    if (query.size() > ref.size())
      JANUS_INPUT_ERROR((src / "query").string() << ": --gt-same-index with " << query.size()
                                                 << " queries but only " << ref.size() << " references in "
                                                 << (src / "ref").string());
    for (size_t q = 0; q < query.size(); ++q) gt.correct[q] = {static_cast<int>(q)};
  } else {
    if (!fs::is_regular_file(im.gt_csv)) JANUS_INPUT_ERROR(im.gt_csv.string() << ": cannot open (--gt)");
    gt = ReadGroundTruthCsv(im.gt_csv, NamesOf(query), NamesOf(ref));
  }
  const cv::Size first = ReadImage(ref[0], cv::IMREAD_COLOR).size();
  if (im.size.empty()) target = DefaultImportSize(first);
  if ((target.height / 16) * (target.width / 16) < kMinGridCells)
    JANUS_LOG_WARN("import: at {}x{} a stride-16 feature grid is only {}x{} cells (< {}): keypoints and VLAD "
                   "will have few locations; a larger --size gives a finer grid",
                   target.width, target.height, target.height / 16, target.width / 16, kMinGridCells);
  if (target != first && im.size.empty())
    JANUS_LOG_INFO("import: {}x{} images resized to {}x{} (default: at least {} px wide; --size WxH to choose)",
                   first.width, first.height, target.width, target.height, kMinDefaultImportWidth);
  BuildAtomically(out, [&](const fs::path& tmp) {
    DatasetWriter w(tmp);
    DatasetInfo info;
    info.name = src.filename().string().empty() ? src.parent_path().filename().string() : src.filename().string();
    info.generator = "janus import images";
    info.traverses = {"ref", "query"};
    const std::map<std::string, std::vector<fs::path>> sides = {{"ref", ref}, {"query", query}};
    for (const auto& [name, files] : sides) {
      TraverseInfo t;
      t.name = name;
      t.condition = "unknown";
      t.direction = "unknown";
      t.num_frames = static_cast<int>(files.size());
      t.cameras = {"front"};
      t.extra["source"] = (src / name).string();
      w.WriteTraverse(t);
      w.WriteCalib(name, DefaultCamera("front", target.width, target.height, 60, false));
      Progress progress("import " + name, static_cast<long>(files.size()));
      std::string names;
      for (size_t f = 0; f < files.size(); ++f) {
        cv::Mat img = ReadImage(files[f], cv::IMREAD_COLOR);
        if (img.size() != target)
          cv::resize(img, img, target, 0, 0, img.cols > target.width ? cv::INTER_AREA : cv::INTER_LINEAR);
        w.WriteRgb(name, "front", static_cast<int>(f), img);
        names += files[f].filename().string() + "\n";
        progress.Tick();
      }
      WriteFileAtomic(SourceFilesPath(tmp, name), names);
    }
    w.WriteInfo(info);
    WriteGroundTruthCsv(GroundTruthCsvPath(Dataset::Open(tmp), "ref", "query"), gt);
  });
  std::ostringstream s;
  s << "imported " << ref.size() << " reference and " << query.size() << " query images (" << target.width << "x"
    << target.height << ") -> " << out.string();
  return s.str();
}

}  // namespace janus::importers
