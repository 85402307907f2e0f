// Importer of one SYNTHIA-SEQS sequence folder (Ros et al., CVPR 2016): RGB/, Depth/,
// GT/LABELS/ and CameraParams/ of one stereo side, the front (Omni_F) and rear (Omni_B)
// cameras, with depth (16-bit PNG, centimetres), labels and poses.
#pragma once

#include <filesystem>
#include <string>

namespace janus::importers {

// Writes `source` (a SYNTHIA-SEQS-xx-YYYY folder) as a dataset of one traverse
// ("traverse", condition = the folder's name made safe) into `output`, atomically. `side`:
// Stereo_Left or Stereo_Right. Poses: SYNTHIA's column-major world_from_camera of the front
// camera, y up, mapped to janus's z-up vehicle pose on the ground plane. InputError naming
// the file on bad input. Returns a one-line summary.
std::string ImportSynthia(const std::filesystem::path& source, const std::filesystem::path& output,
                          const std::string& side);

}  // namespace janus::importers
