#include "analysis/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {

bool GroundTruth::IsCorrect(int query, int match, double radius_m) const {
  if (match < 0 || query < 0 || query >= num_queries()) return false;
  const auto& c = correct[query];
  if (!has_positions()) return std::find(c.begin(), c.end(), match) != c.end();
  if (match >= static_cast<int>(reference_positions.size())) return false;
  for (int g : c)
    if ((reference_positions[match] - reference_positions[g]).norm() <= radius_m + 1e-9) return true;
  return false;
}

GroundTruth GroundTruthFromPositions(const std::vector<Eigen::Vector2d>& ref,
                                     const std::vector<Eigen::Vector2d>& query) {
  if (ref.empty()) JANUS_INPUT_ERROR("ground truth: the reference has no frames");
  GroundTruth gt;
  gt.source = "positions";
  gt.reference_positions = ref;
  gt.query_positions = query;
  for (const auto& q : query) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (size_t r = 0; r < ref.size(); ++r) {
      const double d = (ref[r] - q).squaredNorm();
      if (d < bd) {
        bd = d;
        best = static_cast<int>(r);
      }
    }
    gt.correct.push_back({best});
  }
  return gt;
}

GroundTruth GroundTruthFromDataset(const Dataset& ds, const std::string& ref_traverse,
                                   const std::string& query_traverse) {
  auto positions = [&](const std::string& t) {
    std::vector<Eigen::Vector2d> p;
    for (const auto& fp : ds.ReadPoses(t)) p.push_back(fp.world_from_vehicle.translation.head<2>());
    return p;
  };
  return GroundTruthFromPositions(positions(ref_traverse), positions(query_traverse));
}

namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string Trim(std::string v) {
  while (!v.empty() && (v.front() == ' ' || v.front() == '"' || v.front() == '\t')) v.erase(v.begin());
  while (!v.empty() && (v.back() == ' ' || v.back() == '"' || v.back() == '\t' || v.back() == '\r'))
    v.pop_back();
  return v;
}

// Resolves CSV fields to frames of one traverse by the rule of ReadGroundTruthCsv.
class FrameResolver {
 public:
  FrameResolver(const FrameNames& names, const char* what) : names_(names), what_(what) {
    for (int f = 0; f < static_cast<int>(names.files.size()); ++f) {
      const fs::path p(names.files[f]);
      by_name_.emplace(p.filename().string(), f);
      by_stem_.emplace(p.stem().string(), f);
      const std::string stem = p.stem().string();
      if (AllDigits(stem) && stem.size() < 10) by_number_.emplace(std::stol(stem), f);
    }
  }
  // The frame a field names, or -1 when it names none (InputError for an ambiguous or
  // out-of-range index when `strict`).
  int Resolve(const std::string& raw, const std::string& where, bool strict) const {
    const std::string field = Trim(raw);
    if (AllDigits(field)) {
      const long v = field.size() < 10 ? std::stol(field) : -1;
      if (v < 0 || v >= names_.num_frames) {
        if (!strict) return -1;
        JANUS_INPUT_ERROR(where << ": " << what_ << " frame " << field << " does not exist (the "
                                << what_ << " traverse has " << names_.num_frames
                                << " frames, indices 0.." << names_.num_frames - 1 << ")");
      }
      auto it = by_number_.find(v);
      if (it != by_number_.end() && it->second != v) {
        if (!strict) return -1;
        JANUS_INPUT_ERROR(where << ": " << what_ << " '" << field << "' is ambiguous: frame index " << v
                                << " is " << names_.files[v] << " but " << names_.files[it->second]
                                << " is frame " << it->second
                                << " (digits are 0-based frame indices; write the file name to mean a file)");
      }
      return static_cast<int>(v);
    }
    const std::string base = fs::path(field).filename().string();
    if (auto it = by_name_.find(base); it != by_name_.end()) return it->second;
    if (auto it = by_stem_.find(base); it != by_stem_.end()) return it->second;
    if (!strict) return -1;
    if (names_.files.empty())
      JANUS_INPUT_ERROR(where << ": " << what_ << " frame '" << field
                              << "' is not a frame index (file names resolve only against an imported "
                                 "dataset, which records them in source_files.txt)");
    JANUS_INPUT_ERROR(where << ": " << what_ << " frame '" << field << "' is neither a frame index nor "
                            << "the file name or stem of one of the " << names_.num_frames << " "
                            << what_ << " images");
  }

 private:
  const FrameNames& names_;
  const char* what_;
  std::map<std::string, int> by_name_, by_stem_;
  std::map<long, int> by_number_;
};

}  // namespace

GroundTruth ReadGroundTruthCsv(const fs::path& path, const FrameNames& query_names,
                               const FrameNames& ref_names) {
  const std::string text = ReadFile(path);
  const FrameResolver query(query_names, "query"), ref(ref_names, "reference");
  GroundTruth gt;
  gt.source = path.string();
  gt.correct.assign(query_names.num_frames, {});
  std::vector<bool> seen(query_names.num_frames, false);
  CsvReader csv(text);
  while (csv.Next()) {
    if (Trim(csv.line()).empty()) continue;
    std::vector<std::string> f = csv.fields();
    for (std::string& field : f) field = Trim(field);
    // A trailing comma ends a line, it does not add an empty reference.
    if (csv.line().back() == ',') f.pop_back();
    const std::string where = path.string() + ":" + std::to_string(csv.line_number());
    if (csv.line_number() == 1 && !AllDigits(f[0]) && query.Resolve(f[0], where, false) < 0) continue;  // header
    if (f.size() < 2) JANUS_INPUT_ERROR(where << ": expected query,ref[,ref...]");
    const int q = query.Resolve(f[0], where, true);
    if (seen[q]) JANUS_INPUT_ERROR(where << ": query " << f[0] << " (frame " << q << ") appears twice");
    seen[q] = true;
    for (size_t i = 1; i < f.size(); ++i) {
      if (f[i].empty()) continue;
      gt.correct[q].push_back(ref.Resolve(f[i], where, true));
    }
  }
  return gt;
}

GroundTruth ReadGroundTruthCsv(const fs::path& path, int num_query, int num_ref) {
  FrameNames q, r;
  q.num_frames = num_query;
  r.num_frames = num_ref;
  return ReadGroundTruthCsv(path, q, r);
}

void WriteGroundTruthCsv(const fs::path& path, const GroundTruth& gt) {
  std::ostringstream s;
  s << "query,ref\n";
  for (int q = 0; q < gt.num_queries(); ++q) {
    if (gt.correct[q].empty()) continue;
    s << q;
    for (int r : gt.correct[q]) s << ',' << r;
    s << '\n';
  }
  WriteFileAtomic(path, s.str());
}

fs::path GroundTruthCsvPath(const Dataset& ds, const std::string& ref, const std::string& query) {
  return ds.root() / query / ("ground_truth_" + ref + ".csv");
}

fs::path SourceFilesPath(const fs::path& root, const std::string& traverse) {
  return root / traverse / "source_files.txt";
}

FrameNames DatasetFrameNames(const Dataset& ds, const std::string& traverse) {
  FrameNames n;
  n.num_frames = ds.ReadTraverse(traverse).num_frames;
  const fs::path p = SourceFilesPath(ds.root(), traverse);
  if (!fs::exists(p)) return n;
  std::istringstream in(ReadFile(p));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) n.files.push_back(line);
  }
  if (static_cast<int>(n.files.size()) != n.num_frames)
    JANUS_INPUT_ERROR(p.string() << ": " << n.files.size() << " file names for " << n.num_frames
                                 << " frames of traverse '" << traverse << "'");
  return n;
}

}  // namespace janus
