// The dataset layout's text files: dataset.yaml, traverse.yaml, poses.csv, calib.yaml.
// The first byte selects which file the input replaces in a valid one-traverse dataset.
#include "core/dataset.h"
#include "fuzz/fuzz_target.h"

namespace {
const char kDataset[] = "name: f\nunits: metres\ntraverses: [t0]\n";
const char kTraverse[] =
    "condition: overcast_summer\ndirection: forward\nframe_spacing_m: 5\nnum_frames: 2\n"
    "cameras: [front]\n";
const char kPoses[] =
    "frame,t,distance_m,x,y,z,qw,qx,qy,qz,gps_x,gps_y\n0,0,0,0,0,0,1,0,0,0,0,0\n"
    "1,1,5,5,0,0,1,0,0,0,5,0\n";
const char kCalib[] =
    "camera: front\nwidth: 16\nheight: 12\nK: [10, 0, 8, 0, 10, 6, 0, 0, 1]\n"
    "camera_from_vehicle: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
}  // namespace

JANUS_FUZZ_TARGET {
  if (input.empty()) return;
  const int which = static_cast<unsigned char>(input[0]) % 4;
  const std::string body = input.substr(1);
  using janus::fuzz::WriteScratch;
  const auto root = WriteScratch("ds/dataset.yaml", which == 0 ? body : kDataset).parent_path();
  WriteScratch("ds/t0/traverse.yaml", which == 1 ? body : kTraverse);
  WriteScratch("ds/t0/poses.csv", which == 2 ? body : kPoses);
  WriteScratch("ds/t0/front/calib.yaml", which == 3 ? body : kCalib);
  const janus::Dataset d = janus::Dataset::Open(root);
  for (const auto& t : d.info().traverses) {
    const janus::TraverseInfo info = d.ReadTraverse(t);
    d.ReadPoses(t);
    for (const auto& c : info.cameras) d.ReadCalib(t, c);
  }
}
