// janus import: Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout
// (docs/dataset_format.md, "Importing"); the importers are the library importers/.
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "importers/image_folders.h"
#include "importers/synthia.h"

namespace janus::apps {

void RegisterImport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("import", "Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout");
  cmd->require_subcommand(1);
  {
    CLI::App* c = cmd->add_subcommand("images", "Image folders SRC/ref and SRC/query (VPR-Bench layout), no depth");
    auto src = std::make_shared<std::string>(), out = std::make_shared<std::string>(),
         gt = std::make_shared<std::string>(), size = std::make_shared<std::string>();
    auto same = std::make_shared<bool>(false);
    c->add_option("source", *src, "Folder with ref/ and query/")->required();
    c->add_option("-o,--output", *out, "Dataset folder to write")->required();
    c->add_option("--gt", *gt,
                  "Ground-truth CSV: query,ref[,ref...] rows; a field of digits is a 0-based frame index "
                  "in the sorted order (0, 12), anything else a file name or stem (0000012.jpg, img12)");
    c->add_flag("--gt-same-index", *same, "Query i is the place of reference i");
    c->add_option("--size", *size,
                  "Resize every image to WxH (default: the first reference image's size, enlarged to at "
                  "least 320 px wide, aspect kept; the stride-16 feature grid is H/16 x W/16 of this)");
    c->callback([=] {
      importers::ImageFoldersImport im;
      im.source = *src;
      im.output = *out;
      im.gt_csv = *gt;
      im.gt_same_index = *same;
      im.size = *size;
      std::cout << importers::ImportImageFolders(im) << "\n";
    });
  }
  {
    CLI::App* c = cmd->add_subcommand("synthia", "A SYNTHIA-SEQS sequence folder (RGB, Depth, GT/LABELS, CameraParams)");
    auto src = std::make_shared<std::string>(), out = std::make_shared<std::string>(),
         side = std::make_shared<std::string>("Stereo_Left");
    c->add_option("source", *src, "SYNTHIA-SEQS-xx-YYYY folder")->required();
    c->add_option("-o,--output", *out, "Dataset folder to write")->required();
    c->add_option("--side", *side, "Stereo_Left (default) or Stereo_Right");
    c->callback([=] { std::cout << importers::ImportSynthia(*src, *out, *side) << "\n"; });
  }
}

}  // namespace janus::apps
