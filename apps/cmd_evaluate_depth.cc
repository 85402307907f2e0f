// janus evaluate-depth: depth quality of a depth source against the dataset's gt depth.
//
//   janus evaluate-depth DATASET [--traverse T]... [--camera C]... --source noisy
//       --preset monocular-like --out depth.csv [--frames-out frames.csv] [--config source.yaml]
//
// The summary CSV has one row per (traverse, camera, raw | aligned, band); --frames-out adds
// one row per frame with its fitted scale and shift. Everything is validated before
// anything is computed; files are written atomically.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "analysis/depth_quality/depth_quality.h"
#include "apps/commands.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/safe_path.h"
#include "matcher/depth/depth_source.h"
#include "matcher/parallel.h"

namespace janus::apps {
namespace {
namespace fs = std::filesystem;

struct EvaluateDepthArgs {
  std::string dataset;
  std::vector<std::string> traverses;                // Empty: every traverse with the cameras' depth.
  std::vector<std::string> cameras = {"front"};
  std::string source;  // Overrides the config's type when given.
  std::string config;  // YAML with DepthSourceOptions keys and an optional `quality` map.
  std::string preset;
  std::vector<std::string> noise;  // type=severity
  long long seed = -1;
  std::string external_root;
  std::string external_format;
  double png_scale_m = 0;
  std::string npz_key;
  bool external_resize = false;
  std::string model;   // --source learned: model YAML.
  std::string align;   // --source learned: none, median, robust.
  std::string label;  // The CSV's source column (default: the source type).
  std::string out;
  std::string frames_out;
  std::string figures_out;  // Folder of PNG panels rgb | gt | prediction | error.
  int figure_frames = 4;    // Panels per (traverse, camera), evenly spaced.
  int first = 0;
  int count = -1;
  int threads = 0;
};

DepthNoiseModelOptions ParseNoise(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    JANUS_INPUT_ERROR("--noise '" << spec << "': expected TYPE=SEVERITY, e.g. holes=0.1");
  DepthNoiseModelOptions m;
  m.type = spec.substr(0, eq);
  const std::string v = spec.substr(eq + 1);
  char* end = nullptr;
  m.severity = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    JANUS_INPUT_ERROR("--noise '" << spec << "': severity '" << v << "' is not a number");
  m.Check();
  return m;
}

// Depth in metres as a colour image: log depth over [1, 80] m on the turbo colour map
// (near = red, far = blue), no depth black.
cv::Mat ColourDepth(const cv::Mat& depth) {
  cv::Mat u8(depth.size(), CV_8UC1);
  const double lo = std::log(1.0), hi = std::log(80.0);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const float d = depth.at<float>(r, c);
      const double t = d > 0 ? std::clamp((std::log(d) - lo) / (hi - lo), 0.0, 1.0) : 0.0;
      u8.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(255 * (1 - t)));
    }
  cv::Mat colour;
  cv::applyColorMap(u8, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), depth <= 0);
  return colour;
}

// rgb | gt | prediction | |p - g| / g (0 black .. >= 0.5 white; no gt or prediction blue).
cv::Mat DepthPanel(const cv::Mat& rgb, const cv::Mat& gt, const cv::Mat& pred) {
  cv::Mat err(gt.size(), CV_8UC3, cv::Scalar(255, 0, 0));
  for (int r = 0; r < gt.rows; ++r)
    for (int c = 0; c < gt.cols; ++c) {
      const float g = gt.at<float>(r, c), p = pred.at<float>(r, c);
      if (g <= 0 || p <= 0) continue;
      const uint8_t v = static_cast<uint8_t>(std::lround(255 * std::min(1.0, std::abs(p - g) / g / 0.5)));
      err.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
    }
  cv::Mat bgr = rgb;
  if (bgr.size() != gt.size()) cv::resize(rgb, bgr, gt.size(), 0, 0, cv::INTER_AREA);
  cv::Mat panel;
  cv::hconcat(std::vector<cv::Mat>{bgr, ColourDepth(gt), ColourDepth(pred), err}, panel);
  return panel;
}

void Run(const EvaluateDepthArgs& a) {
  const Dataset dataset = Dataset::Open(a.dataset);
  DepthSourceOptions source;
  DepthQualityOptions quality;
  if (!a.config.empty()) {
    YamlMap map(LoadYamlFile(a.config), a.config);
    YamlMap q = map.Child("quality");
    q.Get("band_edges_m", &quality.band_edges_m);
    q.Get("min_gt_depth_m", &quality.min_gt_depth_m);
    q.Get("max_gt_depth_m", &quality.max_gt_depth_m);
    q.Get("cauchy_scale", &quality.alignment.cauchy_scale);
    q.Get("max_points", &quality.alignment.max_points);
    q.Finish();
    CheckAt(q, [&] { quality.Check(); });
    ReadDepthSourceOptions(&map, &source);
    map.Finish({"quality"});
  }
  if (!a.source.empty()) source.type = a.source;
  if (!a.preset.empty()) source.noisy.preset = a.preset;
  for (const auto& n : a.noise) source.noisy.models.push_back(ParseNoise(n));
  if (a.seed >= 0) source.noisy.seed = static_cast<uint64_t>(a.seed);
  if (!a.external_root.empty()) source.external.root = a.external_root;
  if (!a.external_format.empty()) source.external.format = a.external_format;
  if (a.png_scale_m > 0) source.external.png_scale_m = a.png_scale_m;
  if (!a.npz_key.empty()) source.external.npz_key = a.npz_key;
  if (a.external_resize) source.external.resize = true;
  if (!a.model.empty()) source.learned.model = a.model;
  if (!a.align.empty()) source.learned.align = a.align;
  quality.Check();

  const std::unique_ptr<DepthSource> depth = DepthSource::Create(source);
  // Every (traverse, camera) is validated before anything is computed or written.
  struct Unit {
    std::string traverse, camera;
    int first = 0, last = 0;
  };
  std::vector<Unit> units;
  const bool all_traverses = a.traverses.empty();
  for (const std::string& t : all_traverses ? dataset.info().traverses : a.traverses) {
    const TraverseInfo info = dataset.ReadTraverse(t);
    for (const std::string& c : a.cameras) {
      if (!dataset.HasDepth(t, c)) {
        if (all_traverses) continue;  // Only the traverses that have this camera's depth.
        JANUS_INPUT_ERROR((dataset.root() / t / c / "depth").string()
                          << ": evaluate-depth needs ground-truth depth for the camera");
      }
      depth->Validate(dataset, t, c);
      if (a.first < 0 || a.first >= info.num_frames)
        JANUS_INPUT_ERROR("--first " << a.first << ": traverse '" << t << "' has "
                                     << info.num_frames << " frames");
      const int last = a.count < 0 ? info.num_frames : std::min(info.num_frames, a.first + a.count);
      units.push_back({t, c, a.first, last});
    }
  }
  if (units.empty())
    JANUS_INPUT_ERROR(a.dataset << ": no traverse has ground-truth depth for camera(s) "
                                << a.cameras.front() << (a.cameras.size() > 1 ? ", ..." : ""));

  const std::string label = a.label.empty() ? source.type : a.label;
  std::string csv, frames_csv, summary;
  for (const Unit& u : units) {
    const int n = u.last - u.first;
    std::vector<DepthFrameQuality> per_frame(n);
    Progress progress("evaluate-depth " + u.traverse + "/" + u.camera, n);
    ParallelFor(n, a.threads, [&](long i) {
      const int f = u.first + static_cast<int>(i);
      const cv::Mat gt = dataset.ReadDepth(u.traverse, u.camera, f);
      const cv::Mat pred = depth->Depth(dataset, u.traverse, u.camera, f);
      if (pred.size() != gt.size())
        JANUS_INPUT_ERROR(u.traverse << "/" << u.camera << " frame " << f << ": depth source '"
                                     << source.type << "' gave " << pred.cols << "x" << pred.rows
                                     << ", gt is " << gt.cols << "x" << gt.rows);
      per_frame[i] = EvaluateDepthFrame(quality, f, pred, gt);
      progress.Tick();
    });
    progress.Finish();
    if (!a.figures_out.empty()) {
      fs::create_directories(a.figures_out);
      const int k = std::max(1, std::min(a.figure_frames, n));
      for (int j = 0; j < k; ++j) {
        const int f = u.first + static_cast<int>((static_cast<long>(j) * n) / k);
        const cv::Mat panel = DepthPanel(dataset.ReadRgb(u.traverse, u.camera, f),
                                         dataset.ReadDepth(u.traverse, u.camera, f),
                                         depth->Depth(dataset, u.traverse, u.camera, f));
        const fs::path png = fs::path(a.figures_out) /
                             (label + "_" + u.traverse + "_" + u.camera + "_" + FrameName(f) + ".png");
        WriteImage(png, panel);
      }
    }
    DepthQuality result(quality);
    for (const auto& f : per_frame) result.Add(f);  // Frame order: thread-count independent.
    std::string rows = result.SummaryCsv(u.traverse, u.camera, label);
    std::string frows = result.FramesCsv(u.traverse, u.camera);
    if (!csv.empty()) rows.erase(0, rows.find('\n') + 1);  // One header.
    if (!frames_csv.empty()) frows.erase(0, frows.find('\n') + 1);
    csv += rows;
    frames_csv += frows;
    const DepthMetrics raw = DepthMetrics::From(result.raw_all);
    const DepthMetrics al = DepthMetrics::From(result.aligned_all);
    char line[512];
    std::snprintf(line, sizeof(line),
                  "%s %s/%s frames %d: raw abs_rel %.4f rmse %.3f delta1 %.4f | aligned abs_rel "
                  "%.4f rmse %.3f delta1 %.4f | coverage %.4f\n",
                  label.c_str(), u.traverse.c_str(), u.camera.c_str(), n, raw.abs_rel, raw.rmse,
                  raw.delta1, al.abs_rel, al.rmse, al.delta1, raw.coverage);
    summary += line;
  }
  if (a.out.empty()) {
    std::fputs(csv.c_str(), stdout);
  } else {
    std::string config = "dataset=" + dataset.root().string() + "\n";
    for (const Unit& u : units)
      config += "unit=" + u.traverse + "/" + u.camera + " frames " + std::to_string(u.first) +
                ":" + std::to_string(u.last) + "\n";
    config += "source: " + source.Describe() + "\n";
    WriteFileAtomic(a.out, csv);
    WriteFileAtomic(a.out + ".config.txt", config);
    std::fputs(summary.c_str(), stdout);
    std::printf("-> %s\n", a.out.c_str());
  }
  if (!a.frames_out.empty()) WriteFileAtomic(a.frames_out, frames_csv);
}

}  // namespace

void RegisterEvaluateDepth(CLI::App* app) {
  auto args = std::make_shared<EvaluateDepthArgs>();
  CLI::App* cmd = app->add_subcommand(
      "evaluate-depth",
      "Depth quality of a depth source (gt, noisy, stereo, external, learned) against gt depth: AbsRel, "
      "SqRel, RMSE, RMSE log, delta < 1.25^k, raw and after a robust scale-and-shift "
      "alignment, per depth band (CSV)");
  cmd->add_option("dataset", args->dataset, "Dataset folder")->required();
  cmd->add_option("--traverse,-t", args->traverses,
                  "Traverse (repeatable; default: every traverse with the camera's depth)");
  cmd->add_option("--camera,-c", args->cameras, "Camera (repeatable; default front)");
  cmd->add_option("--source,-s", args->source,
                  "Depth source: gt, noisy, stereo, external, learned (overrides the config's type)");
  cmd->add_option("--config", args->config,
                  "YAML: type, noisy{preset, seed, baseline_m, models}, stereo{...}, "
                  "external{root, format, png_scale_m, npz_key, resize}, learned{model, align, "
                  "align_max_depth_m}, quality{band_edges_m, ...}");
  cmd->add_option("--preset", args->preset, "Noise preset for --source noisy (monocular-like)");
  cmd->add_option("--noise", args->noise,
                  "Noise model TYPE=SEVERITY for --source noisy (repeatable, applied in order)");
  cmd->add_option("--seed", args->seed, "Noise seed");
  cmd->add_option("--external-root", args->external_root,
                  "Folder of external depth maps <root>/<traverse>/<camera>/<frame>.<ext>");
  cmd->add_option("--external-format", args->external_format, "exr, png16 or npz");
  cmd->add_option("--npz-key", args->npz_key, "Array name inside each external .npz (depth)");
  cmd->add_option("--png-scale", args->png_scale_m, "Metres per 16-bit PNG unit (1/256)");
  cmd->add_flag("--external-resize", args->external_resize,
               "Resize external maps of another size to the camera (nearest neighbour)");
  cmd->add_option("--model", args->model,
                  "Depth model YAML for --source learned (default models/janus-depth-v2.yaml)");
  cmd->add_option("--align", args->align,
                  "Per-frame alignment of --source learned to gt: none (default), median, robust");
  cmd->add_option("--label", args->label, "Value of the CSV's source column (default: the source type)");
  cmd->add_option("--out,-o", args->out, "Summary CSV (default: stdout)");
  cmd->add_option("--frames-out", args->frames_out, "Per-frame CSV");
  cmd->add_option("--figures-out", args->figures_out,
                  "Folder for PNG panels rgb | gt | prediction | relative error (log-depth colours "
                  "1-80 m, error 0-0.5)");
  cmd->add_option("--figure-frames", args->figure_frames, "Panels per traverse/camera (default 4)");
  cmd->add_option("--first", args->first, "First frame (default 0)");
  cmd->add_option("--count", args->count, "Number of frames (default all)");
  cmd->add_option("--threads,-j", args->threads, "Worker threads (0 = all cores)");
  cmd->callback([args] {
    if (!args->out.empty()) CheckOutputFile(args->out, "janus evaluate-depth --out", "summary CSV");
    if (!args->frames_out.empty())
      CheckOutputFile(args->frames_out, "janus evaluate-depth --frames-out", "per-frame CSV");
    Run(*args);
  });
}

}  // namespace janus::apps
