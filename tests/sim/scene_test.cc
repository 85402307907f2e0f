#include "sim/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/world.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

Scene Handmade() {
  Scene s;
  s.generator_version = "test";
  s.seed = 18446744073709551615ULL;  // uint64 max survives (not a double)
  s.lane_width_m = 3.25;
  s.drive_begin_m = 10;
  s.drive_end_m = 20.5;
  s.route = {{{0, 0}, 0, 0}, {{1, 0.5}, 1.118034, 0.4636476}};
  SceneObject box;
  box.instance_id = 1;
  box.class_id = 2;
  box.type = "building \"quoted\"\n";
  box.shape = Shape::kBox;
  box.world_from_object.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  box.world_from_object.translation = {1.5, -2.25, 3};
  box.size = {10, 12, 9.5};
  box.material = "brick";
  box.color = {0.5, 0.25, 0.125};
  box.texture_seed = 1234567890123456789ULL;
  box.texture_scale_m = 1.5;
  box.params = {{"window_rows", 3}, {"floor_height_m", 3.1666667}};
  SceneObject poly;
  poly.instance_id = 2;
  poly.class_id = 3;
  poly.type = "road";
  poly.shape = Shape::kPolygon;
  poly.polygon = {{0, 0}, {4, 0}, {4, 3}};
  poly.movable = true;
  poly.group = "car_0001";
  s.objects = {box, poly};
  SceneLight l;
  l.position = {1, 2, 7};
  l.color = {1, 0.85, 0.6};
  l.intensity = 0.75;
  l.range_m = 22;
  s.lights = {l};
  return s;
}

TEST(Scene, JsonRoundTripKeepsEveryField) {
  const Scene a = Handmade();
  const std::string json = SceneToJson(a);
  const Scene b = SceneFromJson(json, "mem.json");
  EXPECT_EQ(b.generator_version, "test");
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_DOUBLE_EQ(b.lane_width_m, 3.25);
  EXPECT_DOUBLE_EQ(b.drive_begin_m, 10);
  EXPECT_DOUBLE_EQ(b.drive_end_m, 20.5);
  ASSERT_EQ(b.route.size(), 2u);
  EXPECT_NEAR(b.route[1].heading, 0.4636476, 5e-7);  // six decimals
  ASSERT_EQ(b.objects.size(), 2u);
  const SceneObject& o = b.objects[0];
  EXPECT_EQ(o.type, a.objects[0].type);
  EXPECT_EQ(o.shape, Shape::kBox);
  EXPECT_EQ(o.texture_seed, 1234567890123456789ULL);
  EXPECT_NEAR((o.world_from_object.translation - a.objects[0].world_from_object.translation).norm(),
              0, 1e-9);
  EXPECT_NEAR(o.world_from_object.rotation.angularDistance(a.objects[0].world_from_object.rotation),
              0, 2e-6);
  EXPECT_NEAR(o.params.at("floor_height_m"), 3.166667, 1e-9);  // six decimals
  EXPECT_EQ(b.objects[1].polygon.size(), 3u);
  EXPECT_TRUE(b.objects[1].movable);
  EXPECT_EQ(b.objects[1].group, "car_0001");
  ASSERT_EQ(b.lights.size(), 1u);
  EXPECT_DOUBLE_EQ(b.lights[0].intensity, 0.75);
  // Canonical: writing what was read gives the same bytes.
  EXPECT_EQ(SceneToJson(b), json);
}

TEST(Scene, GeneratedWorldRoundTripsByteIdentically) {
  WorldOptions o;
  o.route.length_m = 150;
  const Scene a = GenerateWorld(o);
  const std::string json = SceneToJson(a);
  EXPECT_EQ(SceneToJson(SceneFromJson(json, "w.json")), json);
}

TEST(Scene, NumbersAreFixedFormat) {
  Scene s;
  s.lane_width_m = -0.0000001;  // rounds to -0 -> "0"
  s.drive_begin_m = 2.0;
  s.drive_end_m = 1.0 / 3.0;
  const std::string json = SceneToJson(s);
  EXPECT_THAT(json, HasSubstr("\"lane_width_m\": 0,"));
  EXPECT_THAT(json, HasSubstr("\"drive_begin_m\": 2,"));
  EXPECT_THAT(json, HasSubstr("\"drive_end_m\": 0.333333,"));
}

TEST(Scene, WriteAndReadFile) {
  testing_util::TempDir dir;
  const std::string path = (dir.path() / "world" / "scene.json").string();
  WriteScene(path, Handmade());
  EXPECT_EQ(SceneToJson(ReadScene(path)), SceneToJson(Handmade()));
}

std::string ErrorOf(const std::string& json) {
  return testing_util::InputErrorOf([&] { SceneFromJson(json, "bad.json"); }, "no error");
}

TEST(Scene, BadJsonNamesThePlace) {
  EXPECT_EQ(ErrorOf("{\"route\": [}"), "bad.json:1:12: malformed JSON: unexpected character '}'");
  EXPECT_EQ(ErrorOf("{\n\"route\": [],\n\"objects\": [] x"),
            "bad.json:3:15: malformed JSON: expected '}'");
  EXPECT_EQ(ErrorOf("{\"objects\": []}"), "bad.json: route: required field is missing");
  EXPECT_EQ(ErrorOf("{\"route\": [], \"objects\": [{\"instance_id\": 1, \"class_id\": 2, "
                    "\"type\": \"x\", \"shape\": \"blob\", \"world_from_object\": "
                    "{\"q\": [1,0,0,0], \"t\": [0,0,0]}}]}"),
            "bad.json: objects[0].shape: unknown shape 'blob' (expected box, cylinder, cone, "
            "ellipsoid or polygon)");
  EXPECT_EQ(
      ErrorOf("{\"route\": [{\"xy\": [0], \"distance_m\": 0, \"heading\": 0}], \"objects\": []}"),
      "bad.json: route[0].xy: expected a list of 2 numbers");
  EXPECT_EQ(ErrorOf("{\"route\": [], \"objects\": [], \"seed\": -3}"),
            "bad.json: seed: expected a non-negative integer");
  EXPECT_EQ(ErrorOf(""), "bad.json:1:1: malformed JSON: unexpected end of input");
  EXPECT_THAT(ErrorOf("{\"route\": \"x\", \"objects\": []}"), HasSubstr("route: expected a list"));
  // 255 does not fit the renderers' id + 1 label encoding.
  EXPECT_THAT(ErrorOf("{\"route\": [], \"objects\": [{\"instance_id\": 1, \"class_id\": 255, "
                      "\"type\": \"x\", \"shape\": \"box\", \"world_from_object\": "
                      "{\"q\": [1,0,0,0], \"t\": [0,0,0]}}]}"),
              HasSubstr("objects[0].class_id: expected 0..254"));
}

TEST(Scene, MissingFileIsInputError) {
  EXPECT_THROW(ReadScene("/nonexistent/scene.json"), InputError);
}

}  // namespace
}  // namespace janus::sim
