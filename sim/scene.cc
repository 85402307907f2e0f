// Canonical JSON for the world model (sim/scene.h).
//
// Writer: keys sorted, one object / light / route point per line, numbers with at most
// six decimals and no trailing zeros (-0 prints as 0), integers (ids, seeds) exact.
// Reader: a small recursive-descent JSON parser; errors name source:line:col or the
// offending field path.
#include "sim/scene.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "core/error.h"
#include "core/format.h"
#include "core/io.h"

namespace janus::sim {

namespace {

struct ShapeEntry {
  Shape shape;
  const char* name;
};
constexpr ShapeEntry kShapes[] = {
    {Shape::kBox, "box"},         {Shape::kCylinder, "cylinder"},
    {Shape::kCone, "cone"},       {Shape::kEllipsoid, "ellipsoid"},
    {Shape::kPolygon, "polygon"},
};

// ---------------------------------------------------------------- writer

std::string Num(double v) {
  JANUS_CHECK_MSG(std::isfinite(v), "non-finite number in scene");
  char buf[64];
  // std::to_chars: locale-independent (never a decimal comma).
  const auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, 6);
  JANUS_CHECK(res.ec == std::errc());
  std::string s(buf, res.ptr);
  // Trim trailing zeros and a trailing point.
  const size_t dot = s.find('.');
  if (dot != std::string::npos) {
    size_t end = s.size();
    while (end > dot + 1 && s[end - 1] == '0') --end;
    if (end == dot + 1) --end;
    s.resize(end);
  }
  if (s == "-0") s = "0";
  return s;
}

std::string Str(const std::string& s) { return JsonQuote(s); }

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + Num(v.x()) + "," + Num(v.y()) + "," + Num(v.z()) + "]";
}
std::string Vec2(const Eigen::Vector2d& v) { return "[" + Num(v.x()) + "," + Num(v.y()) + "]"; }

std::string PoseJson(const Pose& p) {
  const Eigen::Quaterniond& q = p.rotation;
  return "{\"q\":[" + Num(q.w()) + "," + Num(q.x()) + "," + Num(q.y()) + "," + Num(q.z()) +
         "],\"t\":" + Vec(p.translation) + "}";
}

std::string ObjectJson(const SceneObject& o) {
  // Keys in sorted order.
  std::string s = "{";
  s += "\"class_id\":" + std::to_string(o.class_id);
  s += ",\"color\":" + Vec(o.color);
  s += ",\"group\":" + Str(o.group);
  s += ",\"instance_id\":" + std::to_string(o.instance_id);
  s += ",\"material\":" + Str(o.material);
  s += std::string(",\"movable\":") + (o.movable ? "true" : "false");
  s += ",\"params\":{";
  bool first = true;
  for (const auto& [k, v] : o.params) {  // std::map: sorted
    if (!first) s += ",";
    first = false;
    s += Str(k) + ":" + Num(v);
  }
  s += "}";
  s += ",\"polygon\":[";
  for (size_t i = 0; i < o.polygon.size(); ++i) {
    if (i) s += ",";
    s += Vec2(o.polygon[i]);
  }
  s += "]";
  s += ",\"shape\":" + Str(ShapeName(o.shape));
  s += ",\"size\":" + Vec(o.size);
  s += ",\"texture_scale_m\":" + Num(o.texture_scale_m);
  s += ",\"texture_seed\":" + std::to_string(o.texture_seed);
  s += ",\"type\":" + Str(o.type);
  s += ",\"world_from_object\":" + PoseJson(o.world_from_object);
  s += "}";
  return s;
}

std::string LightJson(const SceneLight& l) {
  return "{\"color\":" + Vec(l.color) + ",\"intensity\":" + Num(l.intensity) +
         ",\"position\":" + Vec(l.position) + ",\"range_m\":" + Num(l.range_m) + "}";
}

std::string RouteJson(const RoutePoint& r) {
  return "{\"distance_m\":" + Num(r.distance_m) + ",\"heading\":" + Num(r.heading) +
         ",\"xy\":" + Vec2(r.xy) + "}";
}

template <typename T, typename F>
void AppendArray(std::string* out, const std::vector<T>& items, F to_json) {
  *out += "[";
  for (size_t i = 0; i < items.size(); ++i) {
    *out += i ? ",\n  " : "\n  ";
    *out += to_json(items[i]);
  }
  *out += items.empty() ? "]" : "\n ]";
}

// ---------------------------------------------------------------- reader

struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  bool b = false;
  std::string text;  // number token or string value
  std::vector<Json> items;
  std::map<std::string, Json> fields;
};

class Parser {
 public:
  Parser(const std::string& s, const std::string& source) : s_(s), source_(source) {}

  Json ParseDocument() {
    Json v = ParseValue(0);
    SkipWs();
    if (pos_ != s_.size()) Error("unexpected trailing characters");
    return v;
  }

 private:
  [[noreturn]] void Error(const std::string& what) const {
    int line = 1, col = 1;
    for (size_t i = 0; i < pos_ && i < s_.size(); ++i) {
      if (s_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    JANUS_INPUT_ERROR(source_ << ":" << line << ":" << col << ": malformed JSON: " << what);
  }
  void SkipWs() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t' || s_[pos_] == '\r'))
      ++pos_;
  }
  bool Consume(char c) {
    SkipWs();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Consume(c)) Error(std::string("expected '") + c + "'");
  }
  bool Literal(const char* word) {
    const size_t n = std::char_traits<char>::length(word);
    if (s_.compare(pos_, n, word) == 0) {
      pos_ += n;
      return true;
    }
    return false;
  }

  Json ParseValue(int depth) {
    if (depth > 64) Error("nesting too deep");
    SkipWs();
    if (pos_ >= s_.size()) Error("unexpected end of input");
    Json v;
    const char c = s_[pos_];
    if (c == '{') {
      ++pos_;
      v.kind = Json::kObject;
      if (Consume('}')) return v;
      do {
        SkipWs();
        if (pos_ >= s_.size() || s_[pos_] != '"') Error("expected a string key");
        std::string key = ParseString();
        Expect(':');
        v.fields[key] = ParseValue(depth + 1);
      } while (Consume(','));
      Expect('}');
    } else if (c == '[') {
      ++pos_;
      v.kind = Json::kArray;
      if (Consume(']')) return v;
      do {
        v.items.push_back(ParseValue(depth + 1));
      } while (Consume(','));
      Expect(']');
    } else if (c == '"') {
      v.kind = Json::kString;
      v.text = ParseString();
    } else if (Literal("true")) {
      v.kind = Json::kBool;
      v.b = true;
    } else if (Literal("false")) {
      v.kind = Json::kBool;
    } else if (Literal("null")) {
      v.kind = Json::kNull;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = Json::kNumber;
      const size_t start = pos_;
      if (s_[pos_] == '-') ++pos_;
      auto digits = [&] {
        const size_t d0 = pos_;
        while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
        if (pos_ == d0) Error("malformed number");
      };
      digits();
      if (pos_ < s_.size() && s_[pos_] == '.') {
        ++pos_;
        digits();
      }
      if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
        ++pos_;
        if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
        digits();
      }
      v.text = s_.substr(start, pos_ - start);
    } else {
      Error(std::string("unexpected character '") + c + "'");
    }
    return v;
  }

  std::string ParseString() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) Error("unterminated string");
      const char c = s_[pos_++];
      if (c == '"') break;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size()) Error("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'u': {
          if (pos_ + 4 > s_.size()) Error("bad \\u escape");
          const unsigned code = std::strtoul(s_.substr(pos_, 4).c_str(), nullptr, 16);
          pos_ += 4;
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default:
          Error("bad escape");
      }
    }
    return out;
  }

  const std::string& s_;
  const std::string& source_;
  size_t pos_ = 0;
};

// Typed access with field-path errors.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    JANUS_INPUT_ERROR(source_ << ": " << path << ": " << what);
  }
  const Json* Field(const Json& obj, const std::string& key, const std::string& path,
                    bool required) const {
    auto it = obj.fields.find(key);
    if (it == obj.fields.end()) {
      if (required) Fail(path + key, "required field is missing");
      return nullptr;
    }
    return &it->second;
  }
  double Number(const Json& v, const std::string& path) const {
    if (v.kind != Json::kNumber) Fail(path, "expected a number");
    double d = 0;
    const auto res = std::from_chars(v.text.data(), v.text.data() + v.text.size(), d);
    if (res.ec != std::errc() || !std::isfinite(d)) Fail(path, "number out of range");
    return d;
  }
  long long Integer(const Json& v, const std::string& path) const {
    if (v.kind != Json::kNumber || v.text.find_first_of(".eE") != std::string::npos)
      Fail(path, "expected an integer");
    return std::strtoll(v.text.c_str(), nullptr, 10);
  }
  uint64_t Unsigned(const Json& v, const std::string& path) const {
    if (v.kind != Json::kNumber || v.text.find_first_of(".eE-") != std::string::npos)
      Fail(path, "expected a non-negative integer");
    return std::strtoull(v.text.c_str(), nullptr, 10);
  }
  std::string String(const Json& v, const std::string& path) const {
    if (v.kind != Json::kString) Fail(path, "expected a string");
    return v.text;
  }
  bool Bool(const Json& v, const std::string& path) const {
    if (v.kind != Json::kBool) Fail(path, "expected true or false");
    return v.b;
  }
  const std::vector<Json>& Array(const Json& v, const std::string& path, size_t n = 0) const {
    if (v.kind != Json::kArray) Fail(path, "expected a list");
    if (n && v.items.size() != n)
      Fail(path, "expected a list of " + std::to_string(n) + " numbers");
    return v.items;
  }
  Eigen::Vector3d Vec3(const Json& v, const std::string& path) const {
    const auto& a = Array(v, path, 3);
    return {Number(a[0], path), Number(a[1], path), Number(a[2], path)};
  }
  Eigen::Vector2d Vec2(const Json& v, const std::string& path) const {
    const auto& a = Array(v, path, 2);
    return {Number(a[0], path), Number(a[1], path)};
  }
  void RequireObject(const Json& v, const std::string& path) const {
    if (v.kind != Json::kObject) Fail(path, "expected an object");
  }

 private:
  std::string source_;
};

}  // namespace

const char* ShapeName(Shape s) {
  for (const auto& e : kShapes)
    if (e.shape == s) return e.name;
  return "unknown";
}

Shape ShapeFromName(const std::string& name) {
  for (const auto& e : kShapes)
    if (name == e.name) return e.shape;
  JANUS_INPUT_ERROR("unknown shape '" << name
                                      << "' (expected box, cylinder, cone, ellipsoid or polygon)");
}

std::string SceneToJson(const Scene& scene) {
  std::string out = "{\n";
  out += " \"drive_begin_m\": " + Num(scene.drive_begin_m) + ",\n";
  out += " \"drive_end_m\": " + Num(scene.drive_end_m) + ",\n";
  out += " \"generator_version\": " + Str(scene.generator_version) + ",\n";
  out += " \"lane_width_m\": " + Num(scene.lane_width_m) + ",\n";
  out += " \"lights\": ";
  AppendArray(&out, scene.lights, LightJson);
  out += ",\n \"objects\": ";
  AppendArray(&out, scene.objects, ObjectJson);
  out += ",\n \"route\": ";
  AppendArray(&out, scene.route, RouteJson);
  out += ",\n \"seed\": " + std::to_string(scene.seed) + "\n}\n";
  return out;
}

Scene SceneFromJson(const std::string& json, const std::string& source_name) {
  const Json root = Parser(json, source_name).ParseDocument();
  const Reader r(source_name);
  r.RequireObject(root, "document");
  Scene scene;
  if (const Json* v = r.Field(root, "generator_version", "", false))
    scene.generator_version = r.String(*v, "generator_version");
  if (const Json* v = r.Field(root, "seed", "", false)) scene.seed = r.Unsigned(*v, "seed");
  if (const Json* v = r.Field(root, "lane_width_m", "", false))
    scene.lane_width_m = r.Number(*v, "lane_width_m");
  if (const Json* v = r.Field(root, "drive_begin_m", "", false))
    scene.drive_begin_m = r.Number(*v, "drive_begin_m");
  if (const Json* v = r.Field(root, "drive_end_m", "", false))
    scene.drive_end_m = r.Number(*v, "drive_end_m");

  const Json* route = r.Field(root, "route", "", true);
  const auto& route_items = r.Array(*route, "route");
  for (size_t i = 0; i < route_items.size(); ++i) {
    const std::string p = "route[" + std::to_string(i) + "].";
    const Json& item = route_items[i];
    r.RequireObject(item, p);
    RoutePoint rp;
    rp.xy = r.Vec2(*r.Field(item, "xy", p, true), p + "xy");
    rp.distance_m = r.Number(*r.Field(item, "distance_m", p, true), p + "distance_m");
    rp.heading = r.Number(*r.Field(item, "heading", p, true), p + "heading");
    scene.route.push_back(rp);
  }

  if (const Json* lights = r.Field(root, "lights", "", false)) {
    const auto& items = r.Array(*lights, "lights");
    for (size_t i = 0; i < items.size(); ++i) {
      const std::string p = "lights[" + std::to_string(i) + "].";
      const Json& item = items[i];
      r.RequireObject(item, p);
      SceneLight l;
      l.position = r.Vec3(*r.Field(item, "position", p, true), p + "position");
      if (const Json* v = r.Field(item, "color", p, false)) l.color = r.Vec3(*v, p + "color");
      if (const Json* v = r.Field(item, "intensity", p, false))
        l.intensity = r.Number(*v, p + "intensity");
      if (const Json* v = r.Field(item, "range_m", p, false))
        l.range_m = r.Number(*v, p + "range_m");
      scene.lights.push_back(l);
    }
  }

  const Json* objects = r.Field(root, "objects", "", true);
  const auto& items = r.Array(*objects, "objects");
  scene.objects.reserve(items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string p = "objects[" + std::to_string(i) + "].";
    const Json& item = items[i];
    r.RequireObject(item, p);
    SceneObject o;
    o.instance_id =
        static_cast<int>(r.Integer(*r.Field(item, "instance_id", p, true), p + "instance_id"));
    o.class_id = static_cast<int>(r.Integer(*r.Field(item, "class_id", p, true), p + "class_id"));
    if (o.class_id < 0 || o.class_id > 254)
      r.Fail(p + "class_id", "expected 0..254 (labels are 8-bit; renderers encode id + 1)");
    o.type = r.String(*r.Field(item, "type", p, true), p + "type");
    const std::string shape = r.String(*r.Field(item, "shape", p, true), p + "shape");
    try {
      o.shape = ShapeFromName(shape);
    } catch (const InputError& e) {
      r.Fail(p + "shape", e.what());
    }
    const Json& pose = *r.Field(item, "world_from_object", p, true);
    r.RequireObject(pose, p + "world_from_object");
    const auto& q =
        r.Array(*r.Field(pose, "q", p + "world_from_object.", true), p + "world_from_object.q", 4);
    const std::string qp = p + "world_from_object.q";
    o.world_from_object.rotation = Eigen::Quaterniond(r.Number(q[0], qp), r.Number(q[1], qp),
                                                      r.Number(q[2], qp), r.Number(q[3], qp));
    // Kept as written (six decimals, norm within ~1e-6 of 1) so that reading and writing
    // again gives the same bytes; renderers normalise.
    if (std::abs(o.world_from_object.rotation.norm() - 1) > 1e-3)
      r.Fail(qp, "not a unit quaternion");
    o.world_from_object.translation =
        r.Vec3(*r.Field(pose, "t", p + "world_from_object.", true), p + "world_from_object.t");
    if (const Json* v = r.Field(item, "size", p, false)) o.size = r.Vec3(*v, p + "size");
    if (const Json* v = r.Field(item, "polygon", p, false)) {
      const auto& pts = r.Array(*v, p + "polygon");
      for (size_t k = 0; k < pts.size(); ++k)
        o.polygon.push_back(r.Vec2(pts[k], p + "polygon[" + std::to_string(k) + "]"));
    }
    if (o.shape == Shape::kPolygon && o.polygon.size() < 3)
      r.Fail(p + "polygon", "a polygon needs at least 3 vertices");
    if (const Json* v = r.Field(item, "material", p, false))
      o.material = r.String(*v, p + "material");
    if (const Json* v = r.Field(item, "color", p, false)) o.color = r.Vec3(*v, p + "color");
    if (const Json* v = r.Field(item, "texture_seed", p, false))
      o.texture_seed = r.Unsigned(*v, p + "texture_seed");
    if (const Json* v = r.Field(item, "texture_scale_m", p, false))
      o.texture_scale_m = r.Number(*v, p + "texture_scale_m");
    if (const Json* v = r.Field(item, "movable", p, false)) o.movable = r.Bool(*v, p + "movable");
    if (const Json* v = r.Field(item, "group", p, false)) o.group = r.String(*v, p + "group");
    if (const Json* v = r.Field(item, "params", p, false)) {
      r.RequireObject(*v, p + "params");
      for (const auto& [k, pv] : v->fields) o.params[k] = r.Number(pv, p + "params." + k);
    }
    scene.objects.push_back(std::move(o));
  }
  return scene;
}

void WriteScene(const std::string& path, const Scene& scene) {
  WriteFileAtomic(path, SceneToJson(scene));
}

Scene ReadScene(const std::string& path) { return SceneFromJson(ReadFile(path), path); }

}  // namespace janus::sim
