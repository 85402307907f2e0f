// Importer of image folders (the VPR-Bench layout): SOURCE/ref/ and SOURCE/query/ hold
// the reference and query images, ground truth from a CSV or by index. No depth, no poses.
#pragma once

#include <filesystem>
#include <string>

namespace janus::importers {

struct ImageFoldersImport {
  std::filesystem::path source;  // Folder with ref/ and query/.
  std::filesystem::path output;  // Dataset folder to write (must not exist, or be empty).
  // Ground truth: a CSV of query,ref[,ref...] rows (frame indices in the sorted order, or
  // file names / stems), or query i is the place of reference i. Exactly one of the two.
  std::filesystem::path gt_csv;
  bool gt_same_index = false;
  // "WxH" to resize every image; "" = DefaultImportSize of the first reference image.
  std::string size;
};

// Writes the dataset: traverses "ref" and "query", camera "front", the images (resized),
// the ground truth CSV and the source file names. Every argument and the ground truth are
// checked before a single image is copied; the output appears atomically. InputError naming
// the file on bad input. Returns a one-line summary.
std::string ImportImageFolders(const ImageFoldersImport& import);

}  // namespace janus::importers
