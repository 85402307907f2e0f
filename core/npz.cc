#include "core/npz.h"

#include <zlib.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {

namespace {

int ItemSize(const std::string& dtype, const std::string& what) {
  if (dtype.size() < 2) JANUS_INPUT_ERROR(what << ": unsupported dtype '" << dtype << "'");
  const char kind = dtype[0];
  const int n = std::atoi(dtype.c_str() + 1);
  const bool ok = (kind == 'f' && (n == 4 || n == 8)) ||
                  ((kind == 'i' || kind == 'u') && (n == 1 || n == 2 || n == 4 || n == 8)) ||
                  (kind == 'b' && n == 1);
  if (!ok)
    JANUS_INPUT_ERROR(what << ": unsupported dtype '" << dtype
                           << "' (supported: float32/64, int8-64, uint8-64, bool)");
  return n;
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename Out>
std::vector<Out> Convert(const NpyArray& a) {
  const int64_t n = a.size();
  std::vector<Out> out(n);
  const uint8_t* p = a.bytes.data();
  const std::string& t = a.dtype;
  for (int64_t i = 0; i < n; ++i) {
    const uint8_t* e = p + i * a.item_size();
    double v = 0;
    if (t == "f4") v = Load<float>(e);
    else if (t == "f8") v = Load<double>(e);
    else if (t == "i1") v = Load<int8_t>(e);
    else if (t == "i2") v = Load<int16_t>(e);
    else if (t == "i4") v = Load<int32_t>(e);
    else if (t == "i8") v = static_cast<double>(Load<int64_t>(e));
    else if (t == "u1" || t == "b1") v = Load<uint8_t>(e);
    else if (t == "u2") v = Load<uint16_t>(e);
    else if (t == "u4") v = Load<uint32_t>(e);
    else if (t == "u8") v = static_cast<double>(Load<uint64_t>(e));
    if constexpr (std::is_same_v<Out, float>) {
      if (t == "f4") {
        out[i] = Load<float>(e);
        continue;
      }
    }
    out[i] = static_cast<Out>(v);
  }
  return out;
}

// The value of 'key' in a numpy header dict: "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"
std::string DictValue(const std::string& h, const std::string& key, const std::string& what) {
  const std::string k = "'" + key + "'";
  size_t p = h.find(k);
  if (p == std::string::npos) JANUS_INPUT_ERROR(what << ": NPY header has no '" << key << "': " << h);
  p = h.find(':', p + k.size());
  if (p == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  if (p >= h.size()) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
  size_t e;
  if (h[p] == '\'') {
    e = h.find('\'', p + 1);
    if (e == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
    return h.substr(p + 1, e - p - 1);
  }
  if (h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) JANUS_INPUT_ERROR(what << ": malformed NPY header: " << h);
    return h.substr(p, e - p + 1);
  }
  if (h[p] == '[' || h[p] == '{')
    JANUS_INPUT_ERROR(what << ": NPY '" << key
                           << "' is a structured/record dtype, which janus does not read");
  e = h.find_first_of(",}", p);
  return h.substr(p, e - p);
}

}  // namespace

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}
int NpyArray::item_size() const { return ItemSize(dtype, "array"); }
std::vector<float> NpyArray::ToFloat() const { return Convert<float>(*this); }
std::vector<double> NpyArray::ToDouble() const { return Convert<double>(*this); }

NpyArray NpyArray::FromFloat(std::vector<int64_t> shape, const float* data) {
  NpyArray a;
  a.dtype = "f4";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}
NpyArray NpyArray::FromDouble(std::vector<int64_t> shape, const double* data) {
  NpyArray a;
  a.dtype = "f8";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 8);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}
NpyArray NpyArray::FromInt32(std::vector<int64_t> shape, const int32_t* data) {
  NpyArray a;
  a.dtype = "i4";
  a.shape = std::move(shape);
  a.bytes.resize(a.size() * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), data, a.bytes.size());
  return a;
}

NpyArray ParseNpy(const std::string& b, const std::string& what) {
  if (b.size() < 10 || b.compare(0, 6, "\x93NUMPY") != 0)
    JANUS_INPUT_ERROR(what << ": not an NPY array (bad magic)");
  const int major = static_cast<uint8_t>(b[6]);
  size_t header_len, offset;
  if (major == 1) {
    header_len = static_cast<uint8_t>(b[8]) | (static_cast<uint8_t>(b[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) JANUS_INPUT_ERROR(what << ": truncated NPY header");
    header_len = Load<uint32_t>(reinterpret_cast<const uint8_t*>(b.data()) + 8);
    offset = 12;
  } else {
    JANUS_INPUT_ERROR(what << ": unsupported NPY version " << major);
  }
  if (offset + header_len > b.size()) JANUS_INPUT_ERROR(what << ": truncated NPY header");
  const std::string h = b.substr(offset, header_len);
  const std::string descr = DictValue(h, "descr", what);
  if (descr.find('O') != std::string::npos)
    JANUS_INPUT_ERROR(what << ": object array (dtype '" << descr
                           << "', stored with pickle); janus never unpickles. Save numeric "
                              "arrays (e.g. float32) instead");
  if (descr.size() < 2) JANUS_INPUT_ERROR(what << ": unsupported dtype '" << descr << "'");
  const char order = descr[0];
  if (order == '>')
    JANUS_INPUT_ERROR(what << ": big-endian dtype '" << descr << "' is not supported");
  NpyArray a;
  a.dtype = (order == '<' || order == '|' || order == '=') ? descr.substr(1) : descr;
  ItemSize(a.dtype, what);
  const std::string fortran = DictValue(h, "fortran_order", what);
  if (fortran.find("True") != std::string::npos)
    JANUS_INPUT_ERROR(what << ": Fortran-order array; janus reads C-order arrays only");
  std::string shape = DictValue(h, "shape", what);
  for (char& c : shape)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::istringstream s(shape);
  std::string tok;
  while (s >> tok) {
    if (!tok.empty() && tok.back() == 'L') tok.pop_back();
    char* end = nullptr;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (*end != '\0' || v < 0) JANUS_INPUT_ERROR(what << ": bad NPY shape " << DictValue(h, "shape", what));
    a.shape.push_back(v);
  }
  const size_t data_bytes = static_cast<size_t>(a.size()) * a.item_size();
  const size_t start = offset + header_len;
  if (b.size() - start < data_bytes)
    JANUS_INPUT_ERROR(what << ": truncated NPY data (" << b.size() - start << " bytes, expected "
                           << data_bytes << ")");
  a.bytes.assign(b.begin() + start, b.begin() + start + data_bytes);
  return a;
}

std::string SerializeNpy(const NpyArray& a) {
  std::ostringstream h;
  h << "{'descr': '" << (a.dtype == "u1" || a.dtype == "i1" || a.dtype == "b1" ? "|" : "<")
    << a.dtype << "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < a.shape.size(); ++i) h << a.shape[i] << (a.shape.size() == 1 || i + 1 < a.shape.size() ? "," : "") << (i + 1 < a.shape.size() ? " " : "");
  h << "), }";
  std::string header = h.str();
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string out = "\x93NUMPY";
  out.push_back(1);
  out.push_back(0);
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>((header.size() >> 8) & 0xff));
  out += header;
  out.append(reinterpret_cast<const char*>(a.bytes.data()), a.bytes.size());
  return out;
}

NpyArray ReadNpy(const fs::path& path) { return ParseNpy(ReadFile(path), path.string()); }

void WriteNpy(const fs::path& path, const NpyArray& a) { WriteFileAtomic(path, SerializeNpy(a)); }

namespace {

uint16_t U16(const std::string& b, size_t p) { return Load<uint16_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }
uint32_t U32(const std::string& b, size_t p) { return Load<uint32_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }
uint64_t U64(const std::string& b, size_t p) { return Load<uint64_t>(reinterpret_cast<const uint8_t*>(b.data()) + p); }

std::string Inflate(const std::string& in, size_t out_size, const std::string& what) {
  std::string out(out_size, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) JANUS_FAILURE("zlib inflateInit2 failed");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const size_t produced = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END || produced != out_size)
    JANUS_INPUT_ERROR(what << ": corrupt deflate data (zlib " << rc << ")");
  return out;
}

std::string Deflate(const std::string& in) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    JANUS_FAILURE("zlib deflateInit2 failed");
  std::string out(deflateBound(&z, in.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) JANUS_FAILURE("zlib deflate failed");
  return out;
}

}  // namespace

std::map<std::string, NpyArray> ReadNpz(const fs::path& path) {
  const std::string what = path.string();
  const std::string b = ReadFile(path);
  // End of central directory: the last "PK\5\6" within the final 64 KiB + 22 bytes.
  if (b.size() < 22) JANUS_INPUT_ERROR(what << ": not an NPZ (zip) file (too short)");
  size_t eocd = std::string::npos;
  const size_t lo = b.size() > 65557 ? b.size() - 65557 : 0;
  for (size_t p = b.size() - 22 + 1; p-- > lo;)
    if (U32(b, p) == 0x06054b50) {
      eocd = p;
      break;
    }
  if (eocd == std::string::npos)
    JANUS_INPUT_ERROR(what << ": not an NPZ (zip) file or truncated (no end of central directory)");
  uint64_t entries = U16(b, eocd + 10);
  uint64_t cd_offset = U32(b, eocd + 16);
  if ((cd_offset == 0xffffffffu || entries == 0xffff) && eocd >= 20 &&
      U32(b, eocd - 20) == 0x07064b50) {
    const uint64_t z64 = U64(b, eocd - 20 + 8);
    if (z64 + 56 > b.size() || U32(b, z64) != 0x06064b50)
      JANUS_INPUT_ERROR(what << ": bad ZIP64 end of central directory");
    entries = U64(b, z64 + 32);
    cd_offset = U64(b, z64 + 48);
  }
  std::map<std::string, NpyArray> out;
  size_t p = cd_offset;
  for (uint64_t i = 0; i < entries; ++i) {
    if (p + 46 > b.size() || U32(b, p) != 0x02014b50)
      JANUS_INPUT_ERROR(what << ": corrupt zip central directory (entry " << i << ")");
    const uint16_t method = U16(b, p + 10);
    uint64_t csize = U32(b, p + 20), usize = U32(b, p + 24);
    const uint16_t name_len = U16(b, p + 28), extra_len = U16(b, p + 30), comment_len = U16(b, p + 32);
    uint64_t local = U32(b, p + 42);
    if (p + 46 + name_len + extra_len > b.size()) JANUS_INPUT_ERROR(what << ": truncated zip directory");
    std::string name = b.substr(p + 46, name_len);
    // ZIP64 extended information: the fields that are 0xffffffff, in order.
    for (size_t e = p + 46 + name_len; e + 4 <= p + 46 + name_len + extra_len;) {
      const uint16_t id = U16(b, e), len = U16(b, e + 2);
      if (id == 0x0001) {
        size_t q = e + 4;
        if (usize == 0xffffffffu) usize = U64(b, q), q += 8;
        if (csize == 0xffffffffu) csize = U64(b, q), q += 8;
        if (local == 0xffffffffu) local = U64(b, q), q += 8;
      }
      e += 4 + len;
    }
    p += 46 + name_len + extra_len + comment_len;
    if (local + 30 > b.size() || U32(b, local) != 0x04034b50)
      JANUS_INPUT_ERROR(what << ": corrupt zip local header for '" << name << "'");
    const size_t data = local + 30 + U16(b, local + 26) + U16(b, local + 28);
    if (data + csize > b.size())
      JANUS_INPUT_ERROR(what << ": truncated entry '" << name << "'");
    std::string raw = b.substr(data, csize);
    std::string npy;
    if (method == 0) {
      npy = std::move(raw);
    } else if (method == 8) {
      npy = Inflate(raw, usize, what + ":" + name);
    } else {
      JANUS_INPUT_ERROR(what << ": entry '" << name << "' uses zip method " << method
                             << " (supported: stored, deflate)");
    }
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0)
      name.resize(name.size() - 4);
    out[name] = ParseNpy(npy, what + ":" + name);
  }
  return out;
}

NpyArray ReadNpzArray(const fs::path& path, const std::string& name) {
  auto all = ReadNpz(path);
  auto it = all.find(name);
  if (it == all.end()) {
    std::string keys;
    for (const auto& [k, v] : all) keys += (keys.empty() ? "" : ", ") + k;
    JANUS_INPUT_ERROR(path.string() << ": no array '" << name << "' (has: " << keys << ")");
  }
  return std::move(it->second);
}

void WriteNpz(const fs::path& path, const std::vector<std::pair<std::string, NpyArray>>& arrays,
              bool compress) {
  std::string zip, cd;
  auto put16 = [](std::string& s, uint16_t v) { s.append(reinterpret_cast<const char*>(&v), 2); };
  auto put32 = [](std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
  for (const auto& [key, array] : arrays) {
    const std::string name = key + ".npy";
    const std::string npy = SerializeNpy(array);
    const std::string body = compress ? Deflate(npy) : npy;
    if (npy.size() >= 0xffffffffu || zip.size() + body.size() >= 0xffffffffu)
      JANUS_FAILURE(path.string() << ": NPZ larger than 4 GiB is not supported by the writer");
    const uint32_t crc = crc32(0, reinterpret_cast<const Bytef*>(npy.data()), npy.size());
    const uint32_t offset = static_cast<uint32_t>(zip.size());
    const uint16_t method = compress ? 8 : 0;
    put32(zip, 0x04034b50); put16(zip, 20); put16(zip, 0); put16(zip, method);
    put16(zip, 0); put16(zip, 0x21);  // time, date (1980-01-01): reproducible bytes
    put32(zip, crc); put32(zip, body.size()); put32(zip, npy.size());
    put16(zip, name.size()); put16(zip, 0);
    zip += name;
    zip += body;
    put32(cd, 0x02014b50); put16(cd, 20); put16(cd, 20); put16(cd, 0); put16(cd, method);
    put16(cd, 0); put16(cd, 0x21); put32(cd, crc); put32(cd, body.size()); put32(cd, npy.size());
    put16(cd, name.size()); put16(cd, 0); put16(cd, 0); put16(cd, 0); put16(cd, 0);
    put32(cd, 0); put32(cd, offset);
    cd += name;
  }
  const uint32_t cd_offset = static_cast<uint32_t>(zip.size());
  zip += cd;
  put32(zip, 0x06054b50); put16(zip, 0); put16(zip, 0);
  put16(zip, arrays.size()); put16(zip, arrays.size());
  put32(zip, cd.size()); put32(zip, cd_offset); put16(zip, 0);
  WriteFileAtomic(path, zip);
}

}  // namespace janus
