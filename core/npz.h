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

NpyArray ReadNpy(const std::filesystem::path& path);
void WriteNpy(const std::filesystem::path& path, const NpyArray& array);

// All arrays of an .npz, keyed by name without ".npy" (e.g. "arr_0").
std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path);
// One array of an .npz; InputError naming the file and the available keys if absent.
NpyArray ReadNpzArray(const std::filesystem::path& path, const std::string& name);
// Writes an .npz (entries in the given order), deflated when `compress`.
void WriteNpz(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, NpyArray>>& arrays, bool compress = false);

}  // namespace janus
