#include "core/io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <mutex>
#include <set>
#include <cmath>
#include <cstdio>
#include <cstring>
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
#include "core/safe_path.h"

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

// Removes stale temporaries of `dir` the first time this process writes there.
void CleanOnce(const fs::path& dir) {
  static std::mutex mutex;
  static std::set<std::string> done;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!done.insert(dir.string()).second) return;
  }
  RemoveStaleTemporaries(dir);
}

}  // namespace

bool IsStaleTemporary(const fs::path& path, std::chrono::seconds min_age) {
  const std::string name = path.filename().string();
  if (name.size() < 2 || name[0] != '.') return false;
  const size_t t = name.rfind(".tmp.");
  if (t == std::string::npos || t == 0) return false;
  size_t p = t + 5, e = p;
  while (e < name.size() && name[e] >= '0' && name[e] <= '9') ++e;
  if (e == p || e - p > 9 || (e < name.size() && name[e] != '.')) return false;
  const long pid = std::stol(name.substr(p, e - p));
  if (pid <= 0 || pid == ::getpid()) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) return false;  // still running
  std::error_code ec;
  const auto mtime = fs::last_write_time(path, ec);
  if (ec) return false;
  return fs::file_time_type::clock::now() - mtime >= min_age;
}

int RemoveStaleTemporaries(const fs::path& dir, std::chrono::seconds min_age) {
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!IsStaleTemporary(it->path(), min_age)) continue;
    std::error_code rec;
    if (fs::remove_all(it->path(), rec) > 0 && !rec) ++removed;
  }
  return removed;
}

void WriteAtomicWith(const fs::path& path,
                     const std::function<void(const fs::path& tmp)>& write) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  CleanOnce(path.has_parent_path() ? path.parent_path() : fs::path("."));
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
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      JANUS_FAILURE(path.string() << ": cannot create its temporary " << tmp.filename().string()
                                  << " (" << std::strerror(errno) << ")");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    // A full disk or a file-size limit (EFBIG: janus ignores SIGXFSZ) ends here; the
    // temporary is removed and `path` keeps what it held.
    if (!out)
      JANUS_FAILURE(path.string() << ": write failed (" << (errno ? std::strerror(errno) : "I/O error")
                                  << "); not written, the temporary removed");
  });
}

std::string ReadFile(const fs::path& path) {
  CheckRegularFileIfExists(path);  // a FIFO or device would block or never end
  std::ifstream in(path, std::ios::binary);
  if (!in) JANUS_INPUT_ERROR(path.string() << ": cannot open file (missing or unreadable)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {
uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
}  // namespace

namespace {
void CheckExrHeader(const fs::path& path);
}  // namespace

void CheckImageHeader(const fs::path& path) {
  // The PNG signature and IHDR (the first 24 bytes) give width and height; an OpenEXR
  // file (which cv::imread decodes with OpenEXR whatever its name: found by fuzz/image)
  // gets the header walk of ReadDepthExr; other formats are left to OpenCV, whose own
  // limit (CV_IO_MAX_IMAGE_PIXELS) applies.
  unsigned char head[24] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  if (in.gcount() >= 4 && std::memcmp(head, "\x76\x2f\x31\x01", 4) == 0) {
    in.close();
    CheckExrHeader(path);
    return;
  }
  if (in.gcount() < 24 || std::memcmp(head, "\x89PNG\r\n\x1a\n", 8) != 0) return;
  if (std::memcmp(head + 12, "IHDR", 4) != 0)
    JANUS_INPUT_ERROR(path.string() << ": PNG without an IHDR header (corrupt)");
  const uint64_t w = BigEndian32(head + 16), h = BigEndian32(head + 20);
  if (w < 1 || h < 1 || w > static_cast<uint64_t>(kMaxImageSide) ||
      h > static_cast<uint64_t>(kMaxImageSide) || w * h > static_cast<uint64_t>(kMaxImagePixels))
    JANUS_INPUT_ERROR(path.string() << ": PNG header says " << w << "x" << h
                                    << ". Violated constraint: 1.." << kMaxImageSide
                                    << " pixels a side, at most " << kMaxImagePixels
                                    << " pixels");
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
  CheckRegularFileIfExists(path);
  CheckImageHeader(path);
  cv::Mat m;
  try {
    m = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    JANUS_INPUT_ERROR(path.string() << ": cannot decode image (" << e.msg << ")");
  }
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

namespace {
// Walks the OpenEXR header (magic, version, then name\0 type\0 int32 size value ...
// up to an empty name) without allocating: OpenEXR allocates an attribute's declared
// size before reading it, so a 400-byte file declaring a 2 GB attribute took seconds and
// gigabytes inside Imf::InputFile (found by fuzz/image). Every size must fit the file.
// The size OpenEXR reads for a value of a fixed-size attribute type, -1 for the others
// (string, stringvector, floatvector, bytes, opaque types read the declared size; chlist
// and preview are checked on their own).
int ExrFixedSize(const std::string& type) {
  static const std::pair<const char*, int> kSizes[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32}, {"compression", 1},
      {"deepImageState", 1}, {"double", 8}, {"envmap", 1},         {"float", 4},
      {"int", 4},         {"keycode", 28}, {"lineOrder", 1},       {"m33d", 72},
      {"m33f", 36},       {"m44d", 128},   {"m44f", 64},           {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2d", 16},            {"v2f", 8},
      {"v2i", 8},         {"v3d", 24},     {"v3f", 12},            {"v3i", 12}};
  for (const auto& [t, n] : kSizes)
    if (type == t) return n;
  return -1;
}

void CheckExrHeader(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) JANUS_INPUT_ERROR(path.string() << ": cannot open file (missing or unreadable)");
  in.seekg(0, std::ios::end);
  const int64_t file_size = static_cast<int64_t>(in.tellg());
  in.seekg(0);
  unsigned char head[8] = {};
  in.read(reinterpret_cast<char*>(head), 8);
  if (in.gcount() < 8 || head[0] != 0x76 || head[1] != 0x2f || head[2] != 0x31 || head[3] != 0x01)
    JANUS_INPUT_ERROR(path.string() << ": not an OpenEXR file (bad magic)");
  const uint32_t version = head[4] | (uint32_t{head[5]} << 8) | (uint32_t{head[6]} << 16) |
                           (uint32_t{head[7]} << 24);
  if (version & 0x1800)  // deep data (0x800) or multi-part (0x1000)
    JANUS_INPUT_ERROR(path.string() << ": multi-part or deep OpenEXR; janus reads single-part depth");
  auto read_name = [&](std::string* out) {
    out->clear();
    for (char c; in.get(c);) {
      if (c == '\0') return true;
      if (out->size() >= 255) return false;
      out->push_back(c);
    }
    return false;
  };
  std::string name, type;
  for (int count = 0;; ++count) {
    if (count > 1000 || !read_name(&name))
      JANUS_INPUT_ERROR(path.string() << ": corrupt OpenEXR header (truncated or bad attribute name)");
    if (name.empty()) return;  // end of header
    if (!read_name(&type))
      JANUS_INPUT_ERROR(path.string() << ": corrupt OpenEXR header (attribute '" << name << "')");
    unsigned char sz[4] = {};
    in.read(reinterpret_cast<char*>(sz), 4);
    const int32_t size = static_cast<int32_t>(sz[0] | (uint32_t{sz[1]} << 8) |
                                              (uint32_t{sz[2]} << 16) | (uint32_t{sz[3]} << 24));
    const int64_t pos = static_cast<int64_t>(in.tellg());
    if (in.gcount() < 4 || pos < 0 || size < 0 || size > file_size - pos)
      JANUS_INPUT_ERROR(path.string() << ": OpenEXR attribute '" << name << "' declares " << size
                                      << " bytes. Violated constraint: within the file ("
                                      << file_size << " bytes)");
    // OpenEXR reads a value of a fixed-size type by its type, not by the declared size, and
    // a preview by its own width x height: where the two disagree its parse leaves this
    // walk's (found by fuzz/image: a 36-byte 'compression' made OpenEXR read on from the
    // middle of the value and allocate an opaque attribute of 1.6 GB). They must agree.
    const int expected = ExrFixedSize(type);
    if (expected >= 0 && size != expected)
      JANUS_INPUT_ERROR(path.string() << ": OpenEXR attribute '" << name << "' of type " << type
                                      << " declares " << size << " bytes. Violated constraint: "
                                      << expected << " bytes");
    if (type == "preview") {
      unsigned char wh[8] = {};
      in.read(reinterpret_cast<char*>(wh), 8);
      const uint64_t w = wh[0] | (uint32_t{wh[1]} << 8) | (uint32_t{wh[2]} << 16) | (uint32_t{wh[3]} << 24);
      const uint64_t h = wh[4] | (uint32_t{wh[5]} << 8) | (uint32_t{wh[6]} << 16) | (uint32_t{wh[7]} << 24);
      if (in.gcount() < 8 || size < 8 || w * h * 4 != static_cast<uint64_t>(size) - 8)
        JANUS_INPUT_ERROR(path.string() << ": OpenEXR preview '" << name << "' of " << w << "x" << h
                                        << " in " << size << " bytes. Violated constraint: 8 + 4 w h bytes");
      in.seekg(pos + size);
      continue;
    }
    if (type == "chlist") {
      // Entries of name, pixel type, pLinear, 3 reserved, x and y sampling; an empty name ends.
      std::string channel;
      for (int k = 0;; ++k) {
        if (k > 1000 || !read_name(&channel))
          JANUS_INPUT_ERROR(path.string() << ": corrupt OpenEXR channel list '" << name << "'");
        if (channel.empty()) break;
        in.seekg(16, std::ios::cur);
      }
      if (static_cast<int64_t>(in.tellg()) != pos + size)
        JANUS_INPUT_ERROR(path.string() << ": OpenEXR channel list '" << name << "' declares " << size
                                        << " bytes but holds " << static_cast<int64_t>(in.tellg()) - pos
                                        << ". Violated constraint: they agree");
      continue;
    }
    in.seekg(size, std::ios::cur);
  }
}
}  // namespace

char* ExrSliceBase(float* data, int min_x, int min_y, int width) {
  const uint64_t offset = static_cast<uint64_t>(static_cast<int64_t>(min_x)) * sizeof(float) +
                          static_cast<uint64_t>(static_cast<int64_t>(min_y)) *
                              (sizeof(float) * static_cast<uint64_t>(width));
  return reinterpret_cast<char*>(reinterpret_cast<uintptr_t>(data) - offset);
}

cv::Mat ReadDepthExr(const fs::path& path) {
  if (!fs::exists(path)) JANUS_INPUT_ERROR(path.string() << ": depth file is missing");
  CheckRegularFileIfExists(path);
  CheckExrHeader(path);
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w64 = static_cast<int64_t>(dw.max.x) - dw.min.x + 1;
    const int64_t h64 = static_cast<int64_t>(dw.max.y) - dw.min.y + 1;
    if (w64 < 1 || h64 < 1 || w64 > kMaxImageSide || h64 > kMaxImageSide ||
        w64 * h64 > kMaxImagePixels)
      JANUS_INPUT_ERROR(path.string() << ": EXR data window is " << w64 << "x" << h64
                                      << ". Violated constraint: 1.." << kMaxImageSide
                                      << " pixels a side, at most " << kMaxImagePixels
                                      << " pixels");
    const int w = static_cast<int>(w64), h = static_cast<int>(h64);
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
    char* base = ExrSliceBase(d.ptr<float>(), dw.min.x, dw.min.y, w);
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
