#include "matcher/torch_model_file.h"

#include <chrono>
#include <ctime>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/io.h"
#include "core/npz.h"
#include "core/rng.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

std::string ShapeText(at::IntArrayRef sizes) {
  std::ostringstream s;
  for (size_t i = 0; i < sizes.size(); ++i) s << (i ? "x" : "") << sizes[i];
  return s.str();
}

}  // namespace

std::string WeightsId(const std::string& bytes) {
  std::ostringstream s;
  s << bytes.size() << ":" << std::hex << HashString(bytes);
  return s.str();
}

std::string UtcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

namespace {

// How a stored tensor differs from the module's `expected` one: "" when it has the same
// shape and type and is laid out as torch.save writes a parameter (contiguous, inside its
// storage). The archive's strides and storage offset are its own: a mutated one (found by
// fuzz/model) passed the shape check and made the first use of the layer throw from inside
// libtorch, or could read past the storage.
std::string StoredTensorMismatch(const torch::Tensor& stored, const torch::Tensor& expected) {
  if (stored.sizes() != expected.sizes())
    return "stored " + ShapeText(stored.sizes()) + ", expected " + ShapeText(expected.sizes());
  if (stored.scalar_type() != expected.scalar_type())
    return std::string("stored as ") + c10::toString(stored.scalar_type()) + ", expected " +
           c10::toString(expected.scalar_type());
  if (!stored.is_contiguous()) return "stored with strides that are not contiguous";
  const uint64_t end = (static_cast<uint64_t>(stored.storage_offset()) + static_cast<uint64_t>(stored.numel())) *
                       static_cast<uint64_t>(stored.element_size());
  if (stored.storage_offset() < 0 || end > stored.storage().nbytes())
    return "stored past the end of its storage (offset " + std::to_string(stored.storage_offset()) + ", " +
           std::to_string(stored.numel()) + " values, storage of " + std::to_string(stored.storage().nbytes()) +
           " bytes)";
  return "";
}

}  // namespace

std::string FirstMismatch(const torch::nn::Module& module, torch::serialize::InputArchive& archive,
                          const std::string& prefix) {
  for (const auto& p : module.named_parameters(/*recurse=*/false)) {
    torch::Tensor stored;
    if (!archive.try_read(p.key(), stored)) return prefix + p.key() + ": missing";
    const std::string m = StoredTensorMismatch(stored, p.value());
    if (!m.empty()) return prefix + p.key() + ": " + m;
  }
  for (const auto& b : module.named_buffers(/*recurse=*/false)) {
    torch::Tensor stored;
    if (!archive.try_read(b.key(), stored, /*is_buffer=*/true)) return prefix + b.key() + ": missing";
    const std::string m = StoredTensorMismatch(stored, b.value());
    if (!m.empty()) return prefix + b.key() + ": " + m;
  }
  for (const auto& c : module.named_children()) {
    torch::serialize::InputArchive sub;
    if (!archive.try_read(c.key(), sub)) return prefix + c.key() + ": missing";
    const std::string m = FirstMismatch(*c.value(), sub, prefix + c.key() + ".");
    if (!m.empty()) return m;
  }
  return "";
}

int CopyMatching(torch::nn::Module& module, const torch::nn::Module& source) {
  torch::NoGradGuard guard;
  int n = 0;
  const auto source_parameters = source.named_parameters();
  for (auto& p : module.named_parameters()) {
    const torch::Tensor* stored = source_parameters.find(p.key());
    if (stored && stored->sizes() == p.value().sizes()) p.value().copy_(*stored), ++n;
  }
  const auto source_buffers = source.named_buffers();
  for (auto& b : module.named_buffers()) {
    const torch::Tensor* stored = source_buffers.find(b.key());
    if (stored && stored->sizes() == b.value().sizes()) b.value().copy_(*stored), ++n;
  }
  return n;
}

int AverageMatching(torch::nn::Module& module, const std::vector<const torch::nn::Module*>& sources) {
  torch::NoGradGuard guard;
  int n = 0;
  auto average = [&](torch::Tensor& target, const std::string& name, bool parameter) {
    std::vector<torch::Tensor> found;
    for (const torch::nn::Module* source : sources) {
      const auto named = parameter ? source->named_parameters() : source->named_buffers();
      const torch::Tensor* stored = named.find(name);
      if (stored && stored->sizes() == target.sizes()) found.push_back(*stored);
    }
    if (found.empty()) return;
    if (!torch::isFloatingType(target.scalar_type())) {
      target.copy_(found.back());
    } else {
      torch::Tensor sum = torch::zeros_like(target, torch::kDouble);
      for (const torch::Tensor& t : found) sum += t.to(torch::kDouble);
      target.copy_(sum / static_cast<double>(found.size()));
    }
    ++n;
  };
  for (auto& p : module.named_parameters()) average(p.value(), p.key(), true);
  for (auto& b : module.named_buffers()) average(b.value(), b.key(), false);
  return n;
}

namespace {

std::string ArchiveBytes(const torch::nn::Module& module) {
  std::ostringstream s;
  torch::serialize::OutputArchive archive;
  module.save(archive);
  archive.save_to(s);
  return s.str();
}

}  // namespace

std::string SaveModuleWeights(const torch::nn::Module& module, const fs::path& weights) {
  const std::string bytes = ArchiveBytes(module);
  WriteFileAtomic(weights, bytes);
  return WeightsId(bytes);
}

fs::path WeightsBeside(const fs::path& yaml_path, const std::string& weights_name) {
  if (weights_name.empty() || fs::path(weights_name).filename().string() != weights_name) return {};
  return yaml_path.parent_path() / weights_name;
}

namespace {

// Walks a pickle (protocols 0-5) opcode by opcode without building anything: every opcode
// must be one pickle defines, every argument must lie inside the bytes (a length-prefixed
// string or bytes object no longer than what is left), memo ids must be the sequential ones
// every pickler writes (BINPUT n is the n-th memo entry, BINGET n an earlier one), and the
// stream must end with STOP. libtorch's unpickler trusts those: a 4-byte string length
// makes it reserve up to 4 GB and a memo id up to 2 x 4 G entries (found by fuzz/model).
// `globals` receives each GLOBAL's and INST's "module name" and each STACK_GLOBAL as
// "(STACK_GLOBAL)": the classes the unpickler would look up (CheckWeightsArchive).
void CheckPickle(const std::string& p, const std::string& what, std::set<std::string>* globals) {
  size_t i = 0;
  uint64_t memo = 0;
  auto need = [&](uint64_t n, const char* op) {
    if (n > p.size() - i)
      JANUS_INPUT_ERROR(what << ": pickle opcode " << op << " at byte " << i << " needs " << n
                             << " bytes, " << p.size() - i << " are left");
  };
  auto uint_le = [&](int bytes, const char* op) {
    need(bytes, op);
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= uint64_t{static_cast<unsigned char>(p[i + k])} << (8 * k);
    i += bytes;
    return v;
  };
  auto line = [&](const char* op) {
    const size_t end = p.find('\n', i);
    if (end == std::string::npos) JANUS_INPUT_ERROR(what << ": pickle opcode " << op << " at byte " << i << " has no end of line");
    i = end + 1;
  };
  auto put = [&](uint64_t id, const char* op) {
    if (id != memo)
      JANUS_INPUT_ERROR(what << ": pickle " << op << " of memo id " << id << " where the next id is " << memo);
    ++memo;
  };
  auto get = [&](uint64_t id, const char* op) {
    if (id >= memo) JANUS_INPUT_ERROR(what << ": pickle " << op << " of memo id " << id << ", only " << memo << " stored");
  };
  while (i < p.size()) {
    const unsigned char op = static_cast<unsigned char>(p[i++]);
    switch (op) {
      case '.':  // STOP
        return;
      case '(': case '0': case '1': case '2': case 'N': case 'R': case 'Q': case ']': case 'a':
      case 'e': case '}': case 's': case 'u': case ')': case 't': case 'b': case 'd': case 'l':
      case 'o': case 0x85: case 0x86: case 0x87: case 0x88: case 0x89: case 0x81: case 0x92:
      case 0x8f: case 0x90: case 0x91: case 0x97: case 0x98:
        break;
      case 0x93:  // STACK_GLOBAL: its names come from the stack.
        globals->insert("(STACK_GLOBAL)");
        break;
      case 0x94:  // MEMOIZE
        ++memo;
        break;
      case 'K': case 0x80: case 0x82: uint_le(1, "1-byte"); break;
      case 'M': case 0x83: uint_le(2, "2-byte"); break;
      case 'J': case 0x84: uint_le(4, "4-byte"); break;
      case 'G': case 0x95: uint_le(8, "8-byte"); break;
      case 'q': put(uint_le(1, "BINPUT"), "BINPUT"); break;
      case 'r': put(uint_le(4, "LONG_BINPUT"), "LONG_BINPUT"); break;
      case 'h': get(uint_le(1, "BINGET"), "BINGET"); break;
      case 'j': get(uint_le(4, "LONG_BINGET"), "LONG_BINGET"); break;
      case 'U': case 'C': case 0x8c: case 0x8a: {
        const uint64_t n = uint_le(1, "short string");
        need(n, "short string");
        i += n;
        break;
      }
      case 'X': case 'B': case 'T': case 0x8b: {
        const uint64_t n = uint_le(4, "string");
        need(n, "string");
        i += n;
        break;
      }
      case 0x8d: case 0x8e: case 0x96: {
        const uint64_t n = uint_le(8, "8-byte-length string");
        need(n, "8-byte-length string");
        i += n;
        break;
      }
      case 'I': case 'L': case 'F': case 'S': case 'V': case 'P': line("text"); break;
      case 'p': line("PUT"); ++memo; break;
      case 'g': line("GET"); break;
      case 'c': case 'i': {
        const size_t start = i;
        line("GLOBAL");
        const std::string module = p.substr(start, i - 1 - start);
        const size_t name_start = i;
        line("GLOBAL");
        globals->insert(module + " " + p.substr(name_start, i - 1 - name_start));
        break;
      }
      default:
        JANUS_INPUT_ERROR(what << ": not a pickle: unknown opcode 0x" << std::hex << int{op} << std::dec << " at byte " << i - 1);
    }
  }
  JANUS_INPUT_ERROR(what << ": pickle ends without STOP");
}

// What libtorch's archive reader would otherwise trust, checked before it runs. A libtorch
// weights archive is a TorchScript module: beside the pickled object tree (data.pkl) and the
// tensors (data/<n>) it carries TorchScript source (code/, constants.pkl) that libtorch's
// loader parses and compiles, and whose methods (__setstate__) the unpickler runs. janus builds
// its networks itself and needs none of it, so:
// - the zip container passes the NPZ reader's directory checks (core/npz.h ReadZipEntries),
//   with declared sizes at most twice the file plus 1 MiB (libtorch allocates each entry's
//   declared size);
// - every entry but data.pkl and the tensors is byte for byte what this libtorch writes for
//   the module that `own` (ArchiveBytes of the freshly built network) holds: downloaded
//   weights never bring code of their own (fuzz/model found libtorch's TorchScript type parser
//   crashing with SIGSEGV on a mutated code/ entry);
// - data.pkl, the one pickle that differs from janus's own, is walked first (CheckPickle), and
//   every class it names (GLOBAL) must be one janus's own data.pkl names: the unpickler hands
//   each name to TorchScript's type parser, which fuzz/model found crashing with SIGSEGV on a
//   mutated name (session 32).
void CheckWeightsArchive(const std::string& bytes, const std::string& own, const std::string& weights) {
  const auto tensor = [](const std::string& name) {
    const size_t slash = name.find('/');
    return slash != std::string::npos && name.compare(slash + 1, 5, "data/") == 0;
  };
  const auto pickle = [](const std::string& name) {
    const size_t slash = name.find('/');
    return slash != std::string::npos && name.compare(slash + 1, std::string::npos, "data.pkl") == 0;
  };
  const auto not_tensor = [&](const std::string& name) { return !tensor(name); };
  NpzLimits limits;
  limits.max_total_bytes = 2 * static_cast<uint64_t>(std::max(bytes.size(), own.size())) + (uint64_t{1} << 20);
  limits.max_array_bytes = limits.max_total_bytes;
  const std::string what = weights + ": not a readable weights archive";
  const auto entries = ReadZipEntries(bytes, what, limits, not_tensor);
  const auto own_entries = ReadZipEntries(own, "janus's own archive", limits, not_tensor);
  for (const auto& [name, content] : entries) {
    if (pickle(name)) continue;
    const auto same = own_entries.find(name);
    if (same == own_entries.end() || same->second != content)
      JANUS_INPUT_ERROR(weights << ": not janus weights: entry " << name
                                << " is not what janus writes for this architecture (janus reads weights "
                                   "archives only with the TorchScript code it writes itself, with this libtorch)");
  }
  // And every entry janus writes is there: an archive whose directory janus reads as empty
  // or short while libtorch's reader finds more would otherwise pass unchecked (fuzz/model,
  // session 32: an end-of-directory record whose total count was mutated to 0).
  for (const auto& [name, content] : own_entries)
    if (!entries.count(name))
      JANUS_INPUT_ERROR(weights << ": not janus weights: entry " << name
                                << " is missing (janus reads weights archives only as it writes them)");
  std::set<std::string> own_globals;
  for (const auto& [name, content] : own_entries)
    if (pickle(name)) CheckPickle(content, "janus's own archive: entry " + name, &own_globals);
  for (const auto& [name, content] : entries) {
    if (!pickle(name)) continue;
    std::set<std::string> globals;
    CheckPickle(content, what + ": entry " + name, &globals);
    for (const std::string& g : globals)
      if (!own_globals.count(g))
        JANUS_INPUT_ERROR(weights << ": not janus weights: entry " << name << " names the class '" << g
                                  << "', which janus's own weights of this architecture do not");
  }
}

}  // namespace

void LoadModuleWeights(torch::nn::Module& module, const fs::path& weights, const fs::path& yaml_path,
                       const std::string& weights_id) {
  if (!fs::is_regular_file(weights))
    JANUS_INPUT_ERROR(weights.string() << ": weights file named by " << yaml_path.string()
                                       << " is missing or not a regular file");
  const std::string bytes = ReadFile(weights);
  const std::string id = WeightsId(bytes);
  if (id != weights_id)
    JANUS_INPUT_ERROR(weights.string() << ": size:hash is " << id << " but " << yaml_path.string()
                                       << " key 'weights_id' says " << weights_id
                                       << " (truncated, corrupted or from another model)");
  CheckWeightsArchive(bytes, ArchiveBytes(module), weights.string());
  try {
    torch::serialize::InputArchive archive;
    std::istringstream s(bytes);
    archive.load_from(s);
    const std::string mismatch = FirstMismatch(module, archive, "");
    if (!mismatch.empty())
      JANUS_INPUT_ERROR(weights.string() << ": weights do not fit the architecture described by "
                                         << yaml_path.string() << ": parameter " << mismatch);
    module.load(archive);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    JANUS_INPUT_ERROR(weights.string() << ": weights do not fit the architecture described by "
                                       << yaml_path.string() << ": " << what);
  } catch (const std::exception& e) {
    // libtorch's archive reader throws more than c10::Error: a corrupt code/ entry of the
    // archive gives torch::jit::ErrorReport (found by fuzz/model; it ended the process).
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    JANUS_INPUT_ERROR(weights.string() << ": not a readable weights archive: " << what);
  }
}

torch::Tensor ImagesToNormalisedRgb(const std::vector<cv::Mat>& images, int W, int H,
                                    const std::vector<double>& mean, const std::vector<double>& std,
                                    const std::string& who) {
  torch::Tensor out = torch::empty({static_cast<long>(images.size()), 3, H, W});
  float* dst = out.data_ptr<float>();
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Mat img = images[i];
    if (img.empty()) JANUS_INPUT_ERROR(who << ": empty image");
    if (img.type() == CV_8UC1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    if (img.type() != CV_8UC3) JANUS_INPUT_ERROR(who << ": image must be 8-bit grey or BGR");
    if (img.cols != W || img.rows != H) cv::resize(img, img, cv::Size(W, H), 0, 0, cv::INTER_AREA);
    float* plane[3] = {dst + (i * 3 + 0) * H * W, dst + (i * 3 + 1) * H * W, dst + (i * 3 + 2) * H * W};
    const float scale[3] = {static_cast<float>(1.0 / (255.0 * std[0])),
                            static_cast<float>(1.0 / (255.0 * std[1])),
                            static_cast<float>(1.0 / (255.0 * std[2]))};
    const float offset[3] = {static_cast<float>(mean[0] / std[0]),
                             static_cast<float>(mean[1] / std[1]),
                             static_cast<float>(mean[2] / std[2])};
    for (int y = 0; y < H; ++y) {
      const uint8_t* row = img.ptr<uint8_t>(y);
      for (int x = 0; x < W; ++x)
        for (int c = 0; c < 3; ++c)  // BGR in, RGB planes out.
          plane[c][y * W + x] = row[3 * x + (2 - c)] * scale[c] - offset[c];
    }
  }
  return out;
}

void EmitModelFileHead(YAML::Emitter& e, const char* format, int format_version,
                       const std::string& architecture, const fs::path& weights,
                       const std::string& weights_id) {
  e << YAML::Key << "format" << YAML::Value << format;
  e << YAML::Key << "format_version" << YAML::Value << format_version;
  e << YAML::Key << "architecture" << YAML::Value << architecture;
  e << YAML::Key << "weights" << YAML::Value << weights.filename().string();
  e << YAML::Key << "weights_id" << YAML::Value << weights_id;
}

void ReadModelFileHead(YamlMap& map, const char* format, int format_version, std::string* architecture,
                       std::string* weights_name, std::string* weights_id) {
  std::string f;
  int version = 0;
  map.Require("format", &f);
  if (f != format) map.Fail("format", "expected '" + std::string(format) + "', got '" + f + "'");
  map.Require("format_version", &version);
  if (version != format_version)
    map.Fail("format_version", "this janus reads version " + std::to_string(format_version) + ", got " +
                                   std::to_string(version));
  map.Require("architecture", architecture);
  map.Require("weights", weights_name);
  map.Require("weights_id", weights_id);
}

fs::path RequireWeightsBeside(YamlMap& map, const fs::path& yaml_path, const std::string& weights_name) {
  const fs::path weights = WeightsBeside(yaml_path, weights_name);
  if (weights.empty())
    map.Fail("weights", "must be a file name beside the YAML (no folders), got '" + weights_name + "'");
  return weights;
}

}  // namespace janus
