// Procedural surface textures: one seeded detail texture per material.
//
// A texture is a luminance-like RGB modulation (mean close to 1) that multiplies the
// object's albedo, so one texture per material serves every object of that material;
// objects differ by their colour and by a UV offset derived from their texture_seed.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace janus::sim {

// Side of a generated texture, pixels.
constexpr int kTextureSize = 256;

// The detail texture of `material` ("asphalt", "brick", "plaster", "glass", "bark",
// "foliage", "grass", "concrete", "metal", "car_paint", "paint", "snow", anything else:
// generic noise), CV_8UC3 (RGB order), kTextureSize x kTextureSize, tileable, from `seed`.
cv::Mat MaterialTexture(const std::string& material, uint64_t seed);

// Tileable value noise in [0, 1] at (x, y) in texture pixels with lattice period
// `period` pixels (kTextureSize must be a multiple of it).
double TileableNoise(uint64_t seed, double x, double y, int period);

}  // namespace janus::sim
