// NumPy .npy / .npz files (the interchange format of seq2single's precomputed data).
//
// Reads NPY versions 1-3 (little-endian, C order; float32, float64, signed/unsigned 8-64-bit
// integers, bool) and NPZ archives whose entries are stored or deflate-compressed (ZIP64
// fields as numpy writes them are understood). Never unpickles: an object array (dtype 'O',
// which numpy stores pickled) is refused with an InputError, as are Fortran-order and
// big-endian arrays. Writes NPY v1 and NPZ (stored or deflated) atomically.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace janus {

struct NpyArray {
  std::string dtype;              // numpy type code without byte order: "f4", "f8", "i4", "u1", "b1", ...
  std::vector<int64_t> shape;     // C-order shape.
  std::vector<uint8_t> bytes;     // Little-endian element data, C order.

  int64_t size() const;           // Number of elements.
  int item_size() const;          // Bytes per element.
  // Element values converted (exactly for float32 / small ints).
  std::vector<float> ToFloat() const;
  std::vector<double> ToDouble() const;

  static NpyArray FromFloat(std::vector<int64_t> shape, const float* data);
  static NpyArray FromDouble(std::vector<int64_t> shape, const double* data);
  static NpyArray FromInt32(std::vector<int64_t> shape, const int32_t* data);
};

// Parses .npy bytes; `what` names the source in errors.
NpyArray ParseNpy(const std::string& bytes, const std::string& what);
std::string SerializeNpy(const NpyArray& array);
// The .npy preamble of a header dict (e.g. "{'descr': '<f4', 'fortran_order': False,
// 'shape': (3,), }"): magic, version 1.0, header length, the dict padded with spaces and a
// newline to a multiple of 64 bytes. What SerializeNpy writes before the data.
std::string NpyHeaderBytes(const std::string& dict);

NpyArray ReadNpy(const std::filesystem::path& path);
void WriteNpy(const std::filesystem::path& path, const NpyArray& array);

// What an NPZ may declare before it is refused. Every offset and size of the zip container
// is bounds-checked against the file; a deflated entry may not declare more than the
// 1032:1 deflate can produce, entries may not overlap, and the NPY header of each entry
// must need exactly the bytes the entry declares (checked before anything is allocated).
struct NpzLimits {
  uint64_t max_array_bytes = uint64_t{2} << 30;  // Largest array (uncompressed), bytes.
  uint64_t max_total_bytes = uint64_t{4} << 30;  // All arrays together, bytes.
  // Called with each array's key and header (dtype, shape; bytes empty) before its data
  // is inflated; throws InputError to refuse an array the layout does not need.
  std::function<void(const std::string& key, const NpyArray& header)> check_header;
};

// All arrays of an .npz, keyed by name without ".npy" (e.g. "arr_0").
std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path,
                                        const NpzLimits& limits = {});
// The arrays of NPZ bytes held in memory; `what` names the source in errors.
std::map<std::string, NpyArray> ParseNpz(const std::string& bytes, const std::string& what,
                                         const NpzLimits& limits = {});
// One array of an .npz (only that entry is inflated); InputError naming the file and the
// available keys if absent.
NpyArray ReadNpzArray(const std::filesystem::path& path, const std::string& name,
                      const NpzLimits& limits = {});
// The zip container under an .npz, for other zip formats (libtorch's weights archives:
// matcher/torch_model_file.cc checks one before libtorch reads it): the uncompressed bytes
// (stored or deflated) of every entry whose name `wanted` accepts, keyed by name, after every
// check ReadNpz makes of the directory (offsets and sizes within the bytes, a stored entry's
// sizes equal, a deflated one within deflate's 1032:1, no entry over limits.max_array_bytes
// nor all over limits.max_total_bytes, no overlaps, no name twice).
std::map<std::string, std::string> ReadZipEntries(const std::string& bytes, const std::string& what,
                                                  const NpzLimits& limits,
                                                  const std::function<bool(const std::string& name)>& wanted);

// Writes an .npz (entries in the given order), deflated when `compress`.
void WriteNpz(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, NpyArray>>& arrays, bool compress = false);

}  // namespace janus
