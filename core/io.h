// File I/O: atomic writes, images, OpenEXR depth.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

namespace janus {

// Writes `contents` to `path` atomically: a temporary file in the same folder, fsync,
// then rename. A reader never sees a half-written file; creates parent folders.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// Runs `write(tmp_path)` to produce a file at a temporary path next to `path`, then
// renames it into place. On exception the temporary file is removed.
void WriteAtomicWith(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

// Reads a whole file; InputError naming the file if missing or unreadable.
std::string ReadFile(const std::filesystem::path& path);

// PNG (or any format cv::imwrite knows from the extension), written atomically.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);
// cv::imread with `flags`; InputError naming the file if it is missing or unreadable.
cv::Mat ReadImage(const std::filesystem::path& path, int flags);

// Depth as float32 metres in a single-channel OpenEXR file whose channel is named "Y"
// (OpenCV 4.6 reads it with cv::imread(path, cv::IMREAD_UNCHANGED) as CV_32FC1).
// Written atomically; values must be finite (0 = no return).
void WriteDepthExr(const std::filesystem::path& path, const cv::Mat& depth_m);
// Reads a single-channel float EXR depth map (any channel name); InputError naming the
// file on a missing/truncated file, a multi-channel image or a non-finite value.
cv::Mat ReadDepthExr(const std::filesystem::path& path);

}  // namespace janus
