#include "sim/render/vtk/textures.h"

#include <algorithm>
#include <cmath>

#include "core/rng.h"

namespace janus::sim {
namespace {

uint64_t Mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double Lattice(uint64_t seed, int ix, int iy) {
  const uint64_t h = Mix(seed ^ Mix(static_cast<uint64_t>(ix) * 0x100000001B3ULL +
                                    static_cast<uint64_t>(iy)));
  return (h >> 11) * (1.0 / 9007199254740992.0);
}

double Smooth(double t) { return t * t * (3 - 2 * t); }

// Sum of `octaves` noise layers, base period `period` pixels, in [0, 1].
double Fbm(uint64_t seed, double x, double y, int period, int octaves) {
  double sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves && period >= 2; ++o) {
    sum += amp * TileableNoise(seed + o * 7919, x, y, period);
    norm += amp;
    amp *= 0.5;
    period /= 2;
  }
  return sum / norm;
}

cv::Vec3b Gray(double v) {
  const int g = std::clamp(static_cast<int>(std::lround(v * 255.0)), 0, 255);
  return cv::Vec3b(g, g, g);
}

cv::Vec3b Rgb(double r, double g, double b) {
  auto c = [](double v) {
    return static_cast<unsigned char>(std::clamp(static_cast<int>(std::lround(v * 255.0)), 0, 255));
  };
  return cv::Vec3b(c(r), c(g), c(b));
}

}  // namespace

double TileableNoise(uint64_t seed, double x, double y, int period) {
  const double cell = static_cast<double>(kTextureSize) / (kTextureSize / period);
  const int n = kTextureSize / period;  // Lattice cells across the texture.
  const double fx = x / cell, fy = y / cell;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double tx = Smooth(fx - x0), ty = Smooth(fy - y0);
  auto at = [&](int ix, int iy) { return Lattice(seed, ((ix % n) + n) % n, ((iy % n) + n) % n); };
  const double a = at(x0, y0), b = at(x0 + 1, y0), c = at(x0, y0 + 1), d = at(x0 + 1, y0 + 1);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

cv::Mat MaterialTexture(const std::string& material, uint64_t seed) {
  const int n = kTextureSize;
  cv::Mat tex(n, n, CV_8UC3);
  Rng rng(DeriveSeed(seed, "speckle/" + material));
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      cv::Vec3b& px = tex.at<cv::Vec3b>(y, x);
      const double fine = TileableNoise(seed, x, y, 4);
      const double mid = Fbm(seed + 1, x, y, 32, 4);
      const double coarse = Fbm(seed + 2, x, y, 128, 2);
      if (material == "asphalt") {
        const double speck = rng.Uniform() < 0.04 ? rng.Uniform(-0.25, 0.25) : 0.0;
        px = Gray(0.78 + 0.22 * (fine - 0.5) + 0.18 * (mid - 0.5) + 0.12 * (coarse - 0.5) + speck);
      } else if (material == "brick") {
        // 8 courses per tile, bricks of 1/4 tile width, staggered by half a brick.
        const int course_h = n / 8, brick_w = n / 4;
        const int course = y / course_h;
        const int xs = (x + (course % 2) * brick_w / 2) % n;
        const bool mortar = (y % course_h) < 3 || (xs % brick_w) < 3;
        const double brick_tone = Lattice(seed + 3, xs / brick_w, course);
        px = mortar ? Gray(1.0 + 0.06 * (fine - 0.5))
                    : Rgb(0.72 + 0.16 * brick_tone + 0.12 * (mid - 0.5),
                          0.66 + 0.14 * brick_tone + 0.12 * (mid - 0.5),
                          0.64 + 0.12 * brick_tone + 0.12 * (mid - 0.5));
      } else if (material == "plaster") {
        px = Gray(0.88 + 0.08 * (fine - 0.5) + 0.16 * (mid - 0.5) + 0.14 * (coarse - 0.5));
      } else if (material == "concrete") {
        const bool joint = (x % (n / 2)) < 2 || (y % (n / 2)) < 2;
        px = Gray((joint ? 0.62 : 0.86) + 0.14 * (fine - 0.5) + 0.14 * (mid - 0.5));
      } else if (material == "paving") {
        // Square slabs with joints, each slab its own tone.
        const int slab = n / 4;
        const bool joint = (x % slab) < 2 || (y % slab) < 2;
        const double tone = Lattice(seed + 9, x / slab, y / slab);
        px = Gray((joint ? 0.6 : 0.8 + 0.14 * tone) + 0.1 * (fine - 0.5) + 0.08 * (mid - 0.5));
      } else if (material == "roof_tiles") {
        // Overlapping rows of tiles: dark shadow line at the bottom of every row.
        const int row_h = n / 16, tile_w = n / 8;
        const int r = y / row_h;
        const int xs = (x + (r % 2) * tile_w / 2) % n;
        const double in_row = (y % row_h) / double(row_h);
        const double tone = Lattice(seed + 10, xs / tile_w, r);
        const double edge = (xs % tile_w) < 2 ? 0.8 : 1.0;
        px = Gray((0.62 + 0.35 * in_row + 0.12 * tone) * edge + 0.06 * (fine - 0.5));
      } else if (material == "wood") {
        const double grain = Fbm(seed + 11, x * 4.0, y, 64, 3);
        px = Gray(0.8 + 0.25 * std::sin(12.0 * grain + x * 0.02) * 0.5 + 0.1 * (fine - 0.5));
      } else if (material == "cloth") {
        const bool weave = ((x / 2) + (y / 2)) % 2 == 0;
        px = Gray((weave ? 0.92 : 0.82) + 0.1 * (mid - 0.5));
      } else if (material == "rubber" || material == "skin") {
        px = Gray(0.92 + 0.08 * (fine - 0.5));
      } else if (material == "glass" || material == "car_glass") {
        // Streaky reflections, darker towards the bottom of the pane.
        const double streak = Fbm(seed + 4, x * 4.0, y, 64, 3);
        px = Rgb(0.75 + 0.35 * (streak - 0.5) + 0.15 * (1.0 - y / double(n)),
                 0.80 + 0.35 * (streak - 0.5) + 0.15 * (1.0 - y / double(n)),
                 0.90 + 0.30 * (streak - 0.5) + 0.10 * (1.0 - y / double(n)));
      } else if (material == "bark") {
        const double ridges = Fbm(seed + 5, x * 4.0, y, 128, 3);
        px = Gray(0.55 + 0.6 * (ridges - 0.5) + 0.15 * (fine - 0.5));
      } else if (material == "foliage") {
        // Clumps of leaves with dark gaps.
        const double leaves = Fbm(seed + 6, x, y, 16, 3);
        const double v = leaves > 0.45 ? 0.85 + 0.5 * (leaves - 0.45) : 0.35 + 0.8 * leaves;
        px = Rgb(v * (0.9 + 0.2 * (mid - 0.5)), v, v * (0.85 + 0.2 * (coarse - 0.5)));
      } else if (material == "grass") {
        const double blades = Fbm(seed + 7, x * 4.0, y, 32, 3);
        px = Rgb(0.75 + 0.4 * (blades - 0.5) + 0.1 * (coarse - 0.5),
                 0.80 + 0.4 * (blades - 0.5) + 0.1 * (coarse - 0.5),
                 0.70 + 0.3 * (blades - 0.5));
      } else if (material == "metal") {
        const double brushed = Fbm(seed + 8, x, y * 8.0, 128, 2);
        px = Gray(0.85 + 0.2 * (brushed - 0.5) + 0.05 * (fine - 0.5));
      } else if (material == "car_paint" || material == "paint") {
        px = Gray(0.95 + 0.05 * (fine - 0.5) + 0.04 * (mid - 0.5));
      } else if (material == "snow") {
        px = Gray(0.95 + 0.06 * (fine - 0.5) + 0.06 * (mid - 0.5));
      } else {
        px = Gray(0.85 + 0.12 * (fine - 0.5) + 0.16 * (mid - 0.5));
      }
    }
  }
  return tex;
}

}  // namespace janus::sim
