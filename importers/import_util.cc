#include "importers/import_util.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.h"

namespace fs = std::filesystem;

namespace janus::importers {

namespace {

bool IsImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" || e == ".ppm";
}

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

std::vector<fs::path> ListImages(const fs::path& dir) {
  if (!fs::is_directory(dir)) JANUS_INPUT_ERROR(dir.string() << ": folder does not exist");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && IsImage(e.path())) files.push_back(e.path());
  if (files.empty()) JANUS_INPUT_ERROR(dir.string() << ": no images");
  const bool numeric =
      std::all_of(files.begin(), files.end(), [](const fs::path& p) { return AllDigits(p.stem().string()); });
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    if (numeric) {
      // Compare as numbers without std::stol (a 30-digit stem would overflow it): fewer
      // significant digits first, then digit by digit; ties by name.
      auto digits = [](const fs::path& p) {
        std::string s = p.stem().string();
        s.erase(0, std::min(s.find_first_not_of('0'), s.size()));
        return s;
      };
      const std::string da = digits(a), db = digits(b);
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
    }
    return a.filename() < b.filename();
  });
  return files;
}

MountedCamera DefaultCamera(const std::string& name, int w, int h, double hfov_deg, bool rear) {
  MountedCamera mc;
  mc.name = name;
  mc.camera = Camera::FromHorizontalFov(w, h, hfov_deg);
  // camera (x right, y down, z forward) from vehicle (x forward, y left, z up).
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  if (rear) R = R * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  mc.camera_from_vehicle.rotation = Eigen::Quaterniond(R);
  return mc;
}

void BuildAtomically(const fs::path& out, const std::function<void(const fs::path&)>& build) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    JANUS_INPUT_ERROR(out.string() << ": output exists and is not an empty folder (remove it or choose another -o)");
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  fs::create_directories(parent);
  const fs::path tmp = parent / ("." + out.filename().string() + ".tmp." + std::to_string(::getpid()));
  fs::remove_all(tmp);
  try {
    fs::create_directories(tmp);
    build(tmp);
    if (fs::exists(out)) fs::remove(out);  // the empty folder
    fs::rename(tmp, out);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

cv::Size DefaultImportSize(cv::Size first) {
  if (first.width >= kMinDefaultImportWidth) return first;
  const double s = static_cast<double>(kMinDefaultImportWidth) / first.width;
  return {kMinDefaultImportWidth, std::max(1, static_cast<int>(std::lround(first.height * s)))};
}

}  // namespace janus::importers
