// Tessellation of a Scene into triangle batches, one per (material bucket, world tile).
//
// Rendering thousands of objects as thousands of actors is slow on llvmpipe, so the
// renderer draws one merged triangle mesh per material and tile. Each vertex carries
// its albedo (after the condition's season, snow and rain) and its class id, so one mesh
// gives colours and labels in one pass. Backend-independent (no VTK here).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/render/appearance.h"
#include "sim/render/renderer.h"
#include "sim/scene.h"

namespace janus::sim {

struct TriangleMesh {
  std::vector<float> points;          // x, y, z per vertex, world metres.
  std::vector<float> normals;         // Unit normal per vertex.
  std::vector<float> tcoords;         // u, v per vertex, texture tiles.
  std::vector<unsigned char> albedo;  // r, g, b per vertex (display space, 0..255).
  std::vector<unsigned char> labels;  // class id, 0, 0 per vertex.
  std::vector<int> triangles;         // Three vertex indices per triangle.

  int num_vertices() const { return static_cast<int>(points.size() / 3); }
  int num_triangles() const { return static_cast<int>(triangles.size() / 3); }
};

// A batch: every triangle of one material bucket within one tile.
struct MeshBatch {
  std::string material;  // Texture/material name ("brick", "glass", ...).
  bool emissive = false; // Lit at night (lamp heads, lit windows).
  bool detail = false;   // Small objects and window panes: drawn up to RenderOptions::detail_distance_m.
  long tile_x = 0, tile_y = 0;  // World tile (floor(x / tile_size_m), floor(y / tile_size_m)).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // Bounding-sphere centre, world.
  double radius = 0;                                 // Bounding-sphere radius, m.
  TriangleMesh mesh;
};

struct SceneMeshes {
  std::vector<MeshBatch> batches;     // Deterministic order (by material, then tile).
  std::vector<int> class_ids;         // Sorted class ids present in the meshes.
  long num_triangles = 0;
};

// Tessellates the present objects of `scene` under `appearance`.
SceneMeshes BuildSceneMeshes(const Scene& scene, const Appearance& appearance,
                             const GroupPresence& present, const RenderOptions& options);

// Appends one object (in world coordinates) to `mesh`; exposed for tests. Round shapes
// use `segments` at most, fewer for thin ones (6 below 0.4 m radius, 8 below 0.8 m);
// faces that rest on the ground (bottoms of upright boxes and cylinders) are left out.
void AppendObject(const SceneObject& object, const Eigen::Vector3d& albedo, int segments,
                  TriangleMesh* mesh);

// Triangulates a simple CCW polygon (ear clipping); indices into `polygon`.
std::vector<int> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace janus::sim
