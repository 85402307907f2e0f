#include "matcher/dense_tensor.h"

#include "core/error.h"

namespace janus {

std::string ShapeString(const TensorView& t) {
  return std::to_string(t.rows) + "x" + std::to_string(t.cols) + "x" + std::to_string(t.channels);
}

void CheckSameShape(const TensorView& a, const TensorView& b, const std::string& what) {
  if (a.rows != b.rows || a.cols != b.cols || a.channels != b.channels)
    JANUS_INPUT_ERROR(what << ": tensor shape " << ShapeString(b) << " (rows x cols x C) differs from "
                           << ShapeString(a)
                           << ". Violated constraint: every tensor of a match has the same grid and C");
  if (a.KeypointChannels() != b.KeypointChannels())
    JANUS_INPUT_ERROR(what << ": " << b.KeypointChannels() << " keypoint channels differ from "
                           << a.KeypointChannels()
                           << ". Violated constraint: every tensor of a match has the same keypoint channels");
}

}  // namespace janus
