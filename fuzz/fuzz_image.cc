// Frames: PNG (rgb, labels) through ReadImage and OpenEXR depth through ReadDepthExr. The
// first byte selects the reader.
#include <opencv2/imgcodecs.hpp>

#include "core/io.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET {
  if (input.empty()) return;
  const std::string body = input.substr(1);
  switch (static_cast<unsigned char>(input[0]) % 3) {
    case 0:
      janus::ReadImage(janus::fuzz::WriteScratch("f.png", body), cv::IMREAD_COLOR);
      break;
    case 1:
      janus::ReadImage(janus::fuzz::WriteScratch("f.png", body), cv::IMREAD_UNCHANGED);
      break;
    default:
      janus::ReadDepthExr(janus::fuzz::WriteScratch("f.exr", body));
      break;
  }
}
