// Shared pieces of the importers: listing a folder's images, default cameras, and building a
// dataset folder atomically.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/dataset.h"

namespace janus::importers {

// Images (png, jpg, jpeg, bmp, tif, tiff, ppm; any case) directly in `dir`, ordered
// numerically by stem when every stem is a number, else by file name. InputError naming
// `dir` when it is not a folder or holds no image.
std::vector<std::filesystem::path> ListImages(const std::filesystem::path& dir);

// A pinhole camera of `hfov_deg` on a vehicle (x forward, y left, z up), looking forward,
// or backward when `rear`.
MountedCamera DefaultCamera(const std::string& name, int width, int height, double hfov_deg, bool rear);

// Builds a dataset folder atomically: `build(tmp)` writes into a temporary folder next to
// `out`, renamed to `out` at the end; on any error the temporary folder is removed and `out`
// is untouched. InputError first when `out` exists and is not an empty folder.
void BuildAtomically(const std::filesystem::path& out,
                     const std::function<void(const std::filesystem::path&)>& build);

// The size `janus import images` gives images by default: the first image's size, enlarged
// (aspect kept) to at least kMinDefaultImportWidth pixels wide.
constexpr int kMinDefaultImportWidth = 320;
cv::Size DefaultImportSize(cv::Size first);

}  // namespace janus::importers
