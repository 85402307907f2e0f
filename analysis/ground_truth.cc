#include "analysis/ground_truth.h"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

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
int ParseFrame(const std::string& field, const std::string& where, int limit, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(field.c_str(), &end, 10);
  if (field.empty() || *end != '\0')
    JANUS_INPUT_ERROR(where << ": '" << field << "' is not a " << what << " frame index");
  if (v < 0 || v >= limit)
    JANUS_INPUT_ERROR(where << ": " << what << " frame " << v << " does not exist (the " << what
                            << " traverse has " << limit << " frames)");
  return static_cast<int>(v);
}
}  // namespace

GroundTruth ReadGroundTruthCsv(const fs::path& path, int num_query, int num_ref) {
  const std::string text = ReadFile(path);
  GroundTruth gt;
  gt.source = path.string();
  gt.correct.assign(num_query, {});
  std::vector<bool> seen(num_query, false);
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::string cur;
    std::istringstream ls(line);
    while (std::getline(ls, cur, ',')) {
      while (!cur.empty() && cur.front() == ' ') cur.erase(cur.begin());
      while (!cur.empty() && cur.back() == ' ') cur.pop_back();
      f.push_back(cur);
    }
    const std::string where = path.string() + ":" + std::to_string(lineno);
    if (lineno == 1 && !f.empty() && !f[0].empty() && !std::isdigit(static_cast<unsigned char>(f[0][0])))
      continue;  // header
    if (f.size() < 2) JANUS_INPUT_ERROR(where << ": expected query,ref[,ref...]");
    const int q = ParseFrame(f[0], where, num_query, "query");
    if (seen[q]) JANUS_INPUT_ERROR(where << ": query " << q << " appears twice");
    seen[q] = true;
    for (size_t i = 1; i < f.size(); ++i) {
      if (f[i].empty()) continue;
      gt.correct[q].push_back(ParseFrame(f[i], where, num_ref, "reference"));
    }
  }
  return gt;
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

}  // namespace janus
