// File I/O: atomic writes, images, OpenEXR depth.
#pragma once

#include <chrono>
#include <cstdint>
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

// Temporaries of a killed janus process: an entry named ".<name>.tmp.<pid>[.<...>]" (the
// names WriteAtomicWith, the stage cache and the gnuplot driver use) whose process no
// longer runs on this machine and that was not modified for `min_age`.
bool IsStaleTemporary(const std::filesystem::path& path,
                      std::chrono::seconds min_age = std::chrono::seconds(60));
// Removes the stale temporaries (files or folders) directly in `dir`; returns how many.
// WriteAtomicWith calls it the first time a process writes into a folder, so what a
// kill left behind is cleaned by the next run.
int RemoveStaleTemporaries(const std::filesystem::path& dir,
                           std::chrono::seconds min_age = std::chrono::seconds(60));

// Reads a whole file; InputError naming the file if missing or unreadable.
std::string ReadFile(const std::filesystem::path& path);

// The largest image janus decodes: 16384 pixels a side, 64 megapixels.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 64LL << 20;
// InputError when a PNG's header declares a size outside those limits (checked before
// decoding, so a 60000 x 60000 header is refused unread); other formats pass.
void CheckImageHeader(const std::filesystem::path& path);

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

// The base pointer OpenEXR's Imf::Slice wants for a row-major float image `data` of `width`
// columns holding the data window whose corner is (min_x, min_y): data - (min_x + min_y *
// width) floats, computed in modular integer arithmetic, never as out-of-bounds pointer
// arithmetic (a data window with a negative corner made that undefined: found by fuzz/image).
char* ExrSliceBase(float* data, int min_x, int min_y, int width);

}  // namespace janus
