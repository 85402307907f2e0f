#include "sim/render/vtk/vtk_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <tuple>

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkLightCollection.h>
#include <vtkMatrix4x4.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLShaderProperty.h>
#include <vtkOpenGLState.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>
#include <vtk_glew.h>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/rng.h"
#include "sim/render/vtk/scene_mesh.h"
#include "sim/render/vtk/textures.h"

VTK_MODULE_INIT(vtkRenderingOpenGL2);

namespace janus::sim {
namespace {

template <typename T>
using Ptr = vtkSmartPointer<T>;
template <typename T>
Ptr<T> New() {
  return Ptr<T>::New();
}

// VTK's OpenGL2 shaders support at most this many lights per renderer.
constexpr int kMaxLights = 6;

Ptr<vtkPolyData> ToPolyData(const TriangleMesh& m) {
  auto pd = New<vtkPolyData>();
  const vtkIdType nv = m.num_vertices(), nt = m.num_triangles();
  auto pts = New<vtkFloatArray>();
  pts->SetNumberOfComponents(3);
  pts->SetNumberOfTuples(nv);
  std::copy(m.points.begin(), m.points.end(), pts->GetPointer(0));
  auto points = New<vtkPoints>();
  points->SetData(pts);
  pd->SetPoints(points);
  auto offsets = New<vtkIdTypeArray>();
  offsets->SetNumberOfValues(nt + 1);
  for (vtkIdType t = 0; t <= nt; ++t) offsets->SetValue(t, 3 * t);
  auto conn = New<vtkIdTypeArray>();
  conn->SetNumberOfValues(3 * nt);
  for (vtkIdType i = 0; i < 3 * nt; ++i) conn->SetValue(i, m.triangles[i]);
  auto cells = New<vtkCellArray>();
  cells->SetData(offsets, conn);
  pd->SetPolys(cells);
  auto normals = New<vtkFloatArray>();
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(nv);
  std::copy(m.normals.begin(), m.normals.end(), normals->GetPointer(0));
  pd->GetPointData()->SetNormals(normals);
  auto tc = New<vtkFloatArray>();
  tc->SetName("TCoords");
  tc->SetNumberOfComponents(2);
  tc->SetNumberOfTuples(nv);
  std::copy(m.tcoords.begin(), m.tcoords.end(), tc->GetPointer(0));
  pd->GetPointData()->SetTCoords(tc);
  auto albedo = New<vtkUnsignedCharArray>();
  albedo->SetName("albedo");
  albedo->SetNumberOfComponents(3);
  albedo->SetNumberOfTuples(nv);
  std::copy(m.albedo.begin(), m.albedo.end(), albedo->GetPointer(0));
  pd->GetPointData()->AddArray(albedo);
  auto label_f = New<vtkFloatArray>();  // The class id as a vertex attribute (janusLabel).
  label_f->SetName("label_f");
  label_f->SetNumberOfComponents(1);
  label_f->SetNumberOfTuples(nv);
  for (vtkIdType v = 0; v < nv; ++v) label_f->SetValue(v, m.labels[3 * v]);
  pd->GetPointData()->AddArray(label_f);
  return pd;
}

// The rgb pass also writes the class id of every fragment, as (id + 1) / 255, into the
// alpha channel (flat: no interpolation, no blending), so labels and depth come from the
// same rasterisation as the colours in one pass. Texturing multiplies alpha by the
// texture's (opaque) alpha, so the id is written after it.
void AddLabelToAlpha(vtkActor* actor, vtkPolyDataMapper* mapper) {
  mapper->MapDataArrayToVertexAttribute("janusLabel", "label_f", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
  auto* sp = vtkOpenGLShaderProperty::SafeDownCast(actor->GetShaderProperty());
  JANUS_CHECK(sp != nullptr);
  sp->AddVertexShaderReplacement("//VTK::Color::Dec", true,
                                 "//VTK::Color::Dec\nin float janusLabel;\nflat out float janusLabelVSOutput;", false);
  sp->AddVertexShaderReplacement("//VTK::Light::Impl", true,
                                 "//VTK::Light::Impl\n  janusLabelVSOutput = janusLabel;", false);
  sp->AddFragmentShaderReplacement("//VTK::Output::Dec", true,
                                   "//VTK::Output::Dec\nflat in float janusLabelVSOutput;", false);
  sp->AddFragmentShaderReplacement("//VTK::TCoord::Impl", true,
                                   "//VTK::TCoord::Impl\n  gl_FragData[0].a = (janusLabelVSOutput + 1.0) / 255.0;", false);
}

// Opaque geometry must not blend: the alpha channel carries class ids, not coverage.
void DisableBlending(vtkObject* caller, unsigned long, void*, void*) {
  auto* renderer = vtkRenderer::SafeDownCast(caller);
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(renderer->GetRenderWindow());
  if (window) window->GetState()->vtkglDisable(GL_BLEND);
}

Ptr<vtkPolyDataMapper> ColorMapper(vtkPolyData* pd, const char* array) {
  auto mapper = New<vtkPolyDataMapper>();
  mapper->SetInputData(pd);
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray(array);
  mapper->SetColorModeToDirectScalars();
  mapper->InterpolateScalarsBeforeMappingOff();
  mapper->StaticOn();  // The data never changes after creation.
  return mapper;
}

Ptr<vtkTexture> MakeTexture(const std::string& material, uint64_t seed) {
  const cv::Mat tex = MaterialTexture(material, seed);
  auto image = New<vtkImageData>();
  image->SetDimensions(tex.cols, tex.rows, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < tex.rows; ++y) std::copy(tex.ptr<unsigned char>(y), tex.ptr<unsigned char>(y) + 3 * tex.cols, dst + 3 * tex.cols * y);
  auto texture = New<vtkTexture>();
  texture->SetInputData(image);
  texture->RepeatOn();
  texture->InterpolateOn();
  texture->MipmapOn();
  texture->SetMaximumAnisotropicFiltering(1.0f);  // > 1 costs seconds per frame on llvmpipe.
  return texture;
}

void SetLight(vtkLight* light, const Eigen::Vector3d& position, const Eigen::Vector3d& focal,
              const Eigen::Vector3d& color, double intensity) {
  light->SetPosition(position.data());
  light->SetFocalPoint(focal.data());
  light->SetColor(color.x(), color.y(), color.z());
  light->SetIntensity(intensity);
}

}  // namespace

Eigen::Matrix4d ProjectionFromK(const Camera& c, double n, double f) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  const double w = c.width, h = c.height;
  P(0, 0) = 2 * c.fx() / w;
  P(0, 1) = -2 * c.K(0, 1) / w;  // Skew (0 for our cameras); y flips between frames.
  P(0, 2) = 1 - 2 * c.cx() / w;
  P(1, 1) = 2 * c.fy() / h;
  P(1, 2) = 2 * c.cy() / h - 1;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  return P;
}

double LinearDepth(double zb, double n, double f) {
  if (zb >= 1.0) return 0.0;
  const double ndc = 2 * zb - 1;
  return 2 * f * n / ((f + n) - ndc * (f - n));
}

struct VtkRenderer::Impl {
  RenderOptions options;
  Appearance appearance;
  const Scene* scene = nullptr;
  SceneMeshes meshes;
  Ptr<vtkRenderWindow> rgb_window;
  Ptr<vtkRenderer> rgb_renderer;
  Ptr<vtkCamera> camera;
  std::map<std::string, Ptr<vtkTexture>> textures;
  std::vector<Ptr<vtkActor>> rgb_actors;
  Ptr<vtkLight> sun, sky, headlight;
  std::vector<Ptr<vtkLight>> lamps;
  int width = 0, height = 0;
  // Scratch buffers.
  Ptr<vtkUnsignedCharArray> pixels = New<vtkUnsignedCharArray>();
  std::vector<float> zbuffer;

  void CreateWindows() {
    if (rgb_window) return;
    camera = New<vtkCamera>();
    auto make = [&](Ptr<vtkRenderWindow>* window, Ptr<vtkRenderer>* renderer) {
      *window = New<vtkRenderWindow>();
      (*window)->SetOffScreenRendering(1);
      (*window)->SetMultiSamples(0);
      (*window)->SetSize(16, 16);
      *renderer = New<vtkRenderer>();
      (*renderer)->SetActiveCamera(camera);
      (*renderer)->AutomaticLightCreationOff();
      (*renderer)->UseFXAAOff();
      (*renderer)->SetUseDepthPeeling(0);
      (*window)->AddRenderer(*renderer);
    };
    make(&rgb_window, &rgb_renderer);
    rgb_window->SetAlphaBitPlanes(1);
    auto no_blend = New<vtkCallbackCommand>();
    no_blend->SetCallback(DisableBlending);
    rgb_renderer->AddObserver(vtkCommand::StartEvent, no_blend);
  }

  void Clear() {
    for (auto& a : rgb_actors) rgb_renderer->RemoveActor(a);
    rgb_actors.clear();
    rgb_renderer->RemoveAllLights();
    lamps.clear();
    sun = sky = headlight = nullptr;
  }

  vtkTexture* TextureFor(const std::string& material) {
    auto it = textures.find(material);
    if (it != textures.end()) return it->second;
    auto t = MakeTexture(material, DeriveSeed(scene->seed, "texture/" + material));
    textures[material] = t;
    return t;
  }

  void Build() {
    const Appearance& a = appearance;
    meshes = BuildSceneMeshes(*scene, a, presence, options);
    const double day = 1.0 - a.night;
    const double ambient = (0.24 + 0.16 * a.overcast) * day * std::min(1.0, std::sqrt(a.sky_intensity)) +
                           0.02 * a.night;
    for (const MeshBatch& b : meshes.batches) {
      auto pd = ToPolyData(b.mesh);
      auto actor = New<vtkActor>();
      auto mapper = ColorMapper(pd, "albedo");
      actor->SetMapper(mapper);
      AddLabelToAlpha(actor, mapper);
      vtkProperty* p = actor->GetProperty();
      const bool glossy = b.material == "glass" || b.material == "car_paint" || b.material == "metal";
      p->SetAmbient(b.emissive ? std::min(1.0, ambient + a.night) : ambient);
      p->SetDiffuse(b.emissive ? 1.0 - 0.8 * a.night : 1.0);
      p->SetSpecular((glossy ? 0.35 : 0.0) + 0.35 * a.wetness);
      p->SetSpecularPower(glossy ? 40 : 15 + 25 * a.wetness);
      p->SetSpecularColor(1, 1, 1);
      if (options.textures) actor->SetTexture(TextureFor(b.material));
      rgb_renderer->AddActor(actor);
      rgb_actors.push_back(actor);
    }
    // Sky: gradient from the horizon (bottom of the image) to the zenith (top).
    const Eigen::Vector3d horizon = a.HorizonColor(), zenith = a.ZenithColor();
    rgb_renderer->GradientBackgroundOn();
    rgb_renderer->SetBackground(horizon.x(), horizon.y(), horizon.z());
    rgb_renderer->SetBackground2(zenith.x(), zenith.y(), zenith.z());
    // Lights. Sun: directional, scene-fixed (no shadow maps: they darken lit surfaces).
    int used = 0;
    const Eigen::Vector3d sun_dir = a.SunDirection();
    const double sun_up = std::clamp(a.sun_elevation_deg / 8.0 + 0.5, 0.0, 1.0);
    const double sun_i = a.sun_intensity * (1 - a.overcast) * day * sun_up;
    if (sun_i > 0) {
      sun = New<vtkLight>();
      sun->SetLightTypeToSceneLight();
      sun->PositionalOff();
      SetLight(sun, sun_dir, Eigen::Vector3d::Zero(), a.sun_rgb(), 0.95 * sun_i);
      rgb_renderer->AddLight(sun);
      ++used;
    }
    // Sky light: diffuse from above, tilted so that facades get shading too.
    sky = New<vtkLight>();
    sky->SetLightTypeToSceneLight();
    sky->PositionalOff();
    const Eigen::Vector3d sky_col = (0.5 * a.ZenithColor() + Eigen::Vector3d::Constant(0.5)).cwiseMin(1.0);
    const double sky_i = std::min(1.5, a.sky_intensity) * (0.35 + 0.35 * a.overcast) * day + 0.03 * a.night;
    SetLight(sky, Eigen::Vector3d(0.35, -0.25, 1.0), Eigen::Vector3d::Zero(),
             a.night > 0.5 ? Eigen::Vector3d(0.6, 0.65, 0.9) : sky_col, sky_i);
    rgb_renderer->AddLight(sky);
    ++used;
    if (a.night > 0) {
      if (a.headlights > 0) {  // Follows the camera: the front camera's headlights.
        headlight = New<vtkLight>();
        headlight->SetLightTypeToSceneLight();
        headlight->PositionalOn();
        headlight->SetConeAngle(28);
        headlight->SetExponent(4);
        headlight->SetAttenuationValues(1.0, 0.0, 0.012);
        headlight->SetColor(1.0, 0.95, 0.85);
        headlight->SetIntensity(0.8 * a.night * a.headlights);
        rgb_renderer->AddLight(headlight);
        ++used;
      }
      const int nlamps = std::min<int>({options.max_lamp_lights, kMaxLights - used,
                                         static_cast<int>(scene->lights.size())});
      for (int i = 0; i < nlamps; ++i) {
        auto l = New<vtkLight>();
        l->SetLightTypeToSceneLight();
        l->PositionalOn();
        l->SetConeAngle(180);
        rgb_renderer->AddLight(l);
        lamps.push_back(l);
      }
    }
  }

  void PlaceLamps(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward) {
    if (lamps.empty()) return;
    // The nearest lamps to a point 15 m ahead of the camera.
    const Eigen::Vector3d probe = eye + 15.0 * forward;
    std::vector<std::pair<double, int>> order;
    for (size_t i = 0; i < scene->lights.size(); ++i)
      order.push_back({(scene->lights[i].position - probe).squaredNorm(), static_cast<int>(i)});
    const size_t k = std::min(order.size(), lamps.size());
    std::partial_sort(order.begin(), order.begin() + k, order.end());
    for (size_t j = 0; j < k; ++j) {
      const SceneLight& s = scene->lights[order[j].second];
      lamps[j]->SetPosition(s.position.data());
      lamps[j]->SetFocalPoint(s.position.x(), s.position.y(), s.position.z() - 1);
      lamps[j]->SetColor(s.color.x(), s.color.y(), s.color.z());
      lamps[j]->SetIntensity(0.8 * s.intensity * appearance.night * appearance.street_lamps);
      const double r = std::max(1.0, s.range_m);
      lamps[j]->SetAttenuationValues(1.0, 0.0, 12.0 / (r * r));
    }
  }

  GroupPresence presence;
  StageTimes times;
};

std::string VtkUnavailableReason() {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    return "no X server (DISPLAY is unset). Debian's VTK 9.1 has no EGL/OSMesa: "
           "run through ./janus (starts Xvfb) or under xvfb-run -a";
  return "";
}

VtkRenderer::VtkRenderer(const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  const std::string unavailable = VtkUnavailableReason();
  if (!unavailable.empty()) JANUS_FAILURE("VTK renderer: " << unavailable);
}

VtkRenderer::~VtkRenderer() {
  if (impl_->rgb_window) {
    impl_->Clear();
    impl_->rgb_window->Finalize();
  }
}

long VtkRenderer::num_triangles() const { return impl_->meshes.num_triangles; }
const VtkRenderer::StageTimes& VtkRenderer::stage_times() const { return impl_->times; }
int VtkRenderer::num_actors() const { return static_cast<int>(impl_->rgb_actors.size()); }

void VtkRenderer::SetScene(const Scene& scene, const Appearance& condition, const GroupPresence& present) {
  impl_->CreateWindows();
  impl_->Clear();
  impl_->scene = &scene;
  impl_->appearance = condition;
  impl_->presence = present;
  impl_->Build();
}

RenderResult VtkRenderer::Render(const Camera& cam, const Pose& world_from_camera, uint64_t noise_seed,
                                 const Pose* world_from_vehicle) {
  Impl& m = *impl_;
  JANUS_CHECK_MSG(m.scene != nullptr, "VtkRenderer::Render before SetScene");
  JANUS_CHECK(cam.width > 0 && cam.height > 0);
  const int w = cam.width, h = cam.height;
  if (w != m.width || h != m.height) {
    m.rgb_window->SetSize(w, h);
    m.width = w;
    m.height = h;
  }
  const double n = m.options.near_clip_m, f = m.options.far_clip_m;
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d eye = world_from_camera.translation;
  const Eigen::Vector3d forward = R.col(2), up = -R.col(1);
  m.camera->SetPosition(eye.data());
  const Eigen::Vector3d focal = eye + forward;
  m.camera->SetFocalPoint(focal.data());
  m.camera->SetViewUp(up.data());
  m.camera->SetClippingRange(n, f);
  auto proj = New<vtkMatrix4x4>();
  const Eigen::Matrix4d P = ProjectionFromK(cam, n, f);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) proj->SetElement(i, j, P(i, j));
  m.camera->SetExplicitProjectionTransformMatrix(proj);
  m.camera->UseExplicitProjectionTransformMatrixOn();
  if (m.headlight) {
    // Headlights at the front of the vehicle, 0.7 m up, aimed 12 m ahead on the road.
    Eigen::Vector3d hp = eye - 0.9 * up + 0.5 * forward, hf = hp + 12.0 * forward - 0.7 * up;
    if (world_from_vehicle) {
      hp = *world_from_vehicle * Eigen::Vector3d(2.0, 0, 0.7);
      hf = *world_from_vehicle * Eigen::Vector3d(14.0, 0, 0.0);
    }
    m.headlight->SetPosition(hp.data());
    m.headlight->SetFocalPoint(hf.data());
  }
  m.PlaceLamps(eye, forward);
  if (m.options.detail_distance_m > 0) {
    for (size_t i = 0; i < m.meshes.batches.size(); ++i) {
      const MeshBatch& b = m.meshes.batches[i];
      if (!b.detail) continue;
      const bool near = (b.centre - eye).norm() - b.radius <= m.options.detail_distance_m;
      m.rgb_actors[i]->SetVisibility(near);
    }
  }

  RenderResult out;
  using Clock = std::chrono::steady_clock;
  auto t = Clock::now();
  auto lap = [&](double* acc) {
    const auto now = Clock::now();
    *acc += std::chrono::duration<double>(now - t).count();
    t = now;
  };
  // One pass: colours in rgb, class id + 1 in alpha, depth in the z-buffer.
  m.rgb_window->Render();
  lap(&m.times.render);
  m.rgb_window->GetRGBACharPixelData(0, 0, w - 1, h - 1, 0, m.pixels, 0);
  m.zbuffer.resize(static_cast<size_t>(w) * h);
  m.rgb_window->GetZbufferData(0, 0, w - 1, h - 1, m.zbuffer.data());
  lap(&m.times.read);
  // Rows come bottom-up; the sky (no fragment: z = 1) is labelled sky.
  out.rgb.create(h, w, CV_8UC3);
  out.labels.create(h, w, CV_8UC1);
  out.depth.create(h, w, CV_32FC1);
  const unsigned char* px = m.pixels->GetPointer(0);
  for (int y = 0; y < h; ++y) {
    unsigned char* bgr = out.rgb.ptr<unsigned char>(h - 1 - y);
    unsigned char* label = out.labels.ptr<unsigned char>(h - 1 - y);
    float* depth = out.depth.ptr<float>(h - 1 - y);
    const float* z = m.zbuffer.data() + static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = px + 4 * (static_cast<size_t>(y) * w + x);
      bgr[3 * x] = p[2];
      bgr[3 * x + 1] = p[1];
      bgr[3 * x + 2] = p[0];
      const bool sky = z[x] >= 1.0f;
      label[x] = sky ? static_cast<unsigned char>(kSky) : static_cast<unsigned char>(p[3] - 1);
      depth[x] = sky ? 0.0f : static_cast<float>(LinearDepth(z[x], n, f));
    }
  }
  lap(&m.times.unpack);
  PostProcess(m.appearance, cam.K, out.depth, noise_seed, &out.rgb);
  lap(&m.times.post);
  ++m.times.frames;
  return out;
}

void RegisterVtkRenderer() {
  RegisterRenderer({"vtk",
                    [](const RenderOptions& options) -> std::unique_ptr<Renderer> {
                      return std::make_unique<VtkRenderer>(options);
                    },
                    VtkUnavailableReason});
}

}  // namespace janus::sim
