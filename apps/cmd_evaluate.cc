// janus evaluate: Evaluate matches against ground truth (recall@radius, recall@N, PR/AUC).
#include <iostream>

#include "analysis/covisibility.h"
#include "analysis/ground_truth.h"
#include "analysis/metrics.h"
#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/dataset.h"
#include "core/options.h"
#include "core/safe_path.h"

namespace janus::apps {

void RegisterEvaluate(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("evaluate", "Evaluate matches against ground truth (recall@radius, recall@N, PR/AUC)");
  struct Args {
    std::string matches = "matches.csv", dataset;
    TraversePairFlags traverses;  // The cameras are for --gt covisibility.
    std::string gt = "auto", gt_csv, out;
    bool same_index = false;
    int num_ref = 0;
    EvaluationOptions eval;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("matches", a->matches, "matches.csv written by janus match (default ./matches.csv)");
  cmd->add_option("--dataset", a->dataset, "Dataset (default: from the matches' .yaml)");
  a->traverses.Add(cmd, "default: from the matches' .yaml",
                   "for --gt covisibility; default: from the matches' .yaml");
  cmd->add_option("--gt", a->gt,
                  "Ground truth: auto (the dataset's CSV if present, else positions), positions, csv, "
                  "same-index, covisibility");
  cmd->add_option("--gt-csv", a->gt_csv,
                  "Ground-truth CSV: query,ref[,ref...] rows of 0-based frame indices, or file names / stems "
                  "of an imported dataset's images (docs/dataset_format.md)");
  cmd->add_flag("--gt-same-index", a->same_index, "Query i matches reference i");
  cmd->add_option("--num-ref", a->num_ref, "Reference frames (for --gt-csv / --gt-same-index without a dataset)");
  cmd->add_option("--radius", a->eval.radius_m,
                  "Localisation radius for recall@1, recall@N and PR, metres (default 10; positions only)");
  cmd->add_option("--max-radius", a->eval.max_radius_m,
                  "Recall-vs-radius sweep up to this, metres (default 60; positions only)");
  cmd->add_option("-o,--output", a->out, "Output folder for metrics.csv and pr.csv (default: next to matches)");
  cmd->callback([a] {
    if (!a->out.empty())
      CheckOutputFolder(a->out, "janus evaluate --output", "output folder", /*from_file=*/false);
    const std::vector<QueryMatch> matches = ReadMatchesCsv(a->matches);
    std::filesystem::path cfg = a->matches;
    cfg.replace_extension(".yaml");
    if (std::filesystem::exists(cfg) && a->dataset.empty()) {
      YamlMap map(LoadYamlFile(cfg), cfg.string());
      map.Get("dataset", &a->dataset);
      a->traverses.Read(map);
    }
    const std::string& ref_traverse = a->traverses.ref_traverse;
    const std::string& query_traverse = a->traverses.query_traverse;
    if (a->same_index) a->gt = "same-index";
    if (!a->gt_csv.empty() && a->gt == "auto") a->gt = "csv";
    const int nq = static_cast<int>(matches.size());
    GroundTruth gt;
    std::unique_ptr<Dataset> ds;
    int num_ref = a->num_ref;
    if (!a->dataset.empty()) {
      ds = std::make_unique<Dataset>(Dataset::Open(a->dataset));
      if (ref_traverse.empty() || query_traverse.empty())
        JANUS_INPUT_ERROR("janus evaluate: --ref-traverse and --query-traverse are needed with --dataset");
      num_ref = ds->ReadTraverse(ref_traverse).num_frames;
      const int dq = ds->ReadTraverse(query_traverse).num_frames;
      if (dq != nq)
        JANUS_INPUT_ERROR(a->matches << ": " << nq << " rows but traverse '" << query_traverse
                                     << "' has " << dq << " frames");
      if (a->gt == "auto")
        a->gt = std::filesystem::exists(GroundTruthCsvPath(*ds, ref_traverse, query_traverse)) ? "csv" : "positions";
      if (a->gt == "csv" && a->gt_csv.empty())
        a->gt_csv = GroundTruthCsvPath(*ds, ref_traverse, query_traverse).string();
    }
    if (a->gt == "positions") {
      if (!ds) JANUS_INPUT_ERROR("janus evaluate --gt positions needs a dataset");
      for (const auto& t : {ref_traverse, query_traverse})
        if (!std::filesystem::exists(ds->root() / t / "poses.csv"))
          JANUS_INPUT_ERROR((ds->root() / t / "poses.csv").string()
                            << ": --gt positions needs poses, and this dataset has none for traverse '" << t
                            << "' (" << (ds->info().generator.empty() ? "no generator" : ds->info().generator)
                            << "): use --gt csv (the imported ground_truth_" << ref_traverse
                            << ".csv, or --gt-csv FILE) or --gt same-index");
      gt = GroundTruthFromDataset(*ds, ref_traverse, query_traverse);
    } else if (a->gt == "csv") {
      if (a->gt_csv.empty()) JANUS_INPUT_ERROR("janus evaluate --gt csv needs --gt-csv FILE");
      if (ds) {
        // Frame indices, file names or stems of the imported images (one parser with import).
        gt = ReadGroundTruthCsv(a->gt_csv, DatasetFrameNames(*ds, query_traverse),
                                DatasetFrameNames(*ds, ref_traverse));
      } else {
        if (num_ref <= 0) JANUS_INPUT_ERROR("janus evaluate --gt-csv needs --dataset or --num-ref");
        gt = ReadGroundTruthCsv(a->gt_csv, nq, num_ref);
      }
    } else if (a->gt == "same-index") {
      if (num_ref <= 0) JANUS_INPUT_ERROR("janus evaluate --gt-same-index needs --dataset or --num-ref");
      gt.source = "same-index";
      for (int q = 0; q < nq; ++q) gt.correct.push_back(q < num_ref ? std::vector<int>{q} : std::vector<int>{});
    } else if (a->gt == "covisibility") {
      // Ground truth from rendered geometry: the reference frame that sees most of the
      // query frame (analysis/covisibility.h); cameras from the matches' .yaml or flags.
      if (!ds) JANUS_INPUT_ERROR("janus evaluate --gt covisibility needs a dataset");
      gt = GroundTruthFromCovisibility(*ds, ref_traverse, a->traverses.ref_camera, query_traverse,
                                       a->traverses.query_camera);
    } else {
      JANUS_INPUT_ERROR("janus evaluate: --gt '" << a->gt << "' is not one of auto, positions, csv, same-index, covisibility");
    }
    const Metrics m = Evaluate(matches, gt, a->eval);
    const std::filesystem::path out = a->out.empty() ? std::filesystem::path(a->matches).parent_path() : std::filesystem::path(a->out);
    WriteMetricsCsv(out / "metrics.csv", m);
    WritePrCsv(out / "pr.csv", m);
    std::cout << "ground truth: " << gt.source
              << (gt.has_positions() ? " (positions: radius metrics)" : " (listed references: no radius)") << "\n"
              << m.BriefReport() << "\n"
              << "-> " << (out / "metrics.csv").string() << "\n";
  });
}

}  // namespace janus::apps
