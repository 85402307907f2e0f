#include "core/io.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImathBox.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

fs::path TempPathFor(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  std::ostringstream name;
  name << "." << path.filename().string() << ".tmp." << ::getpid() << "." << counter++
       << path.extension().string();
  return path.parent_path() / name.str();
}

void FsyncPath(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void WriteAtomicWith(const fs::path& path,
                     const std::function<void(const fs::path& tmp)>& write) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = TempPathFor(path);
  try {
    write(tmp);
    FsyncPath(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void WriteFileAtomic(const fs::path& path, const std::string& contents) {
  WriteAtomicWith(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) JANUS_FAILURE(tmp.string() << ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) JANUS_FAILURE(tmp.string() << ": write failed");
  });
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) JANUS_INPUT_ERROR(path.string() << ": cannot open file (missing or unreadable)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  WriteAtomicWith(path, [&](const fs::path& tmp) {
    // Deterministic PNG: fixed compression level.
    std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 3};
    if (!cv::imwrite(tmp.string(), image, params))
      JANUS_FAILURE(tmp.string() << ": cv::imwrite failed");
  });
}

cv::Mat ReadImage(const fs::path& path, int flags) {
  if (!fs::exists(path)) JANUS_INPUT_ERROR(path.string() << ": image file is missing");
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) JANUS_INPUT_ERROR(path.string() << ": cannot decode image (truncated or not an image)");
  return m;
}

void WriteDepthExr(const fs::path& path, const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1) JANUS_FAILURE(path.string() << ": depth must be CV_32FC1");
  cv::Mat d = depth_m.isContinuous() ? depth_m : depth_m.clone();
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      if (!std::isfinite(d.at<float>(r, c)))
        JANUS_FAILURE(path.string() << ": depth at row " << r << " col " << c
                                    << " is not finite");
  WriteAtomicWith(path, [&](const fs::path& tmp) {
    Imf::Header header(d.cols, d.rows);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(tmp.c_str(), header);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(d.ptr<float>()),
                              sizeof(float), sizeof(float) * d.cols));
    file.setFrameBuffer(fb);
    file.writePixels(d.rows);
  });
}

cv::Mat ReadDepthExr(const fs::path& path) {
  if (!fs::exists(path)) JANUS_INPUT_ERROR(path.string() << ": depth file is missing");
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    const Imf::ChannelList& channels = file.header().channels();
    std::string name;
    int count = 0;
    for (auto it = channels.begin(); it != channels.end(); ++it) {
      name = it.name();
      ++count;
    }
    if (count != 1)
      JANUS_INPUT_ERROR(path.string() << ": depth EXR must have exactly one channel, found "
                                      << count);
    cv::Mat d(h, w, CV_32FC1);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(d.ptr<float>()) -
                 (dw.min.x + static_cast<long>(dw.min.y) * w) * sizeof(float);
    fb.insert(name, Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const float v = d.at<float>(r, c);
        if (!std::isfinite(v))
          JANUS_INPUT_ERROR(path.string() << ": depth at row " << r << " col " << c
                                          << " is " << v << ". Violated constraint: finite");
        if (v < 0)
          JANUS_INPUT_ERROR(path.string() << ": depth at row " << r << " col " << c
                                          << " is " << v << ". Violated constraint: >= 0");
      }
    return d;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    JANUS_INPUT_ERROR(path.string() << ": cannot read OpenEXR depth (" << e.what() << ")");
  }
}

}  // namespace janus
