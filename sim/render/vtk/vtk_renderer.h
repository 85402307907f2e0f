// The offscreen VTK 9.1 renderer (backend "vtk").
//
// One offscreen render window, one pass per frame: colours (textured, lit, sky gradient)
// in rgb; the class id of every fragment in alpha (a flat vertex attribute written by a
// shader replacement, blending off, no multisampling, so ids are exact and never
// blended); depth from the same z-buffer. Labels and depth therefore come from the very
// rasterisation that produced the colours. (An earlier design drew a second, flat-shaded
// label pass: twice the geometry work.) The projection matrix is built from K exactly
// (principal point and fx != fy included); depth is linearised from the z-buffer with the
// near/far planes of that matrix.
//
// Debian's VTK 9.1 has neither EGL nor OSMesa: an X server is needed (DISPLAY; ./janus
// starts an Xvfb when it is unset).
#pragma once

#include <memory>
#include <string>

#include "sim/render/renderer.h"

namespace janus::sim {

class VtkRenderer : public Renderer {
 public:
  explicit VtkRenderer(const RenderOptions& options);
  ~VtkRenderer() override;

  void SetScene(const Scene& scene, const Appearance& condition,
                const GroupPresence& present = std::nullopt) override;
  RenderResult Render(const Camera& camera, const Pose& world_from_camera, uint64_t noise_seed,
                      const Pose* world_from_vehicle = nullptr) override;

  // Accumulated wall time per stage since construction, seconds (for janus bench render).
  struct StageTimes {
    double render = 0, read = 0, unpack = 0, post = 0;
    long frames = 0;
  };
  const StageTimes& stage_times() const;

  // Triangles in the current scene's meshes and number of actors (for bench output).
  long num_triangles() const;
  int num_actors() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// OpenGL-style projection matrix (VTK view coordinates: x right, y up, looking down -z)
// that reproduces the pinhole K of a width x height image exactly; rows are
// [2fx/w, 0, 1-2cx/w, 0], [0, 2fy/h, 2cy/h-1, 0], [0, 0, -(f+n)/(f-n), -2fn/(f-n)], [0, 0, -1, 0].
Eigen::Matrix4d ProjectionFromK(const Camera& camera, double near_m, double far_m);

// Planar depth (metres) of a [0, 1] window depth value for that projection; 0 at the far plane.
double LinearDepth(double zbuffer, double near_m, double far_m);

// "" when VTK can render here, else why not (no X server: DISPLAY unset or empty).
std::string VtkUnavailableReason();

// Registers this backend as "vtk" (sim/render/renderer.h); called once by
// RegisterBuiltinRenderers() (sim/render/backends.h).
void RegisterVtkRenderer();

}  // namespace janus::sim
