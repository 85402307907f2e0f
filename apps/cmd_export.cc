// janus export: Export a traverse to another layout (seq2single's precomputed folders).
#include <iostream>

#include "apps/commands.h"
#include "apps/matcher_flags.h"

namespace janus::apps {

void RegisterExport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("export", "Export a traverse to seq2single's precomputed layout");
  struct Args {
    std::string dataset, format = "seq2single", traverse, camera = "front", out, name;
    std::string vlad_traverse, vlad_camera = "front";
    FeatureFlags features;
    VladOptions vlad;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("dataset", a->dataset, "Dataset folder")->required();
  cmd->add_option("--format", a->format, "Output format (seq2single)");
  cmd->add_option("--traverse", a->traverse, "Traverse")->required();
  cmd->add_option("--camera", a->camera, "Camera (default front)");
  cmd->add_option("-o,--output", a->out, "Output root (imgGlobalDesc/, kpDesc_C5Tensor/, depthData/)")->required();
  cmd->add_option("--name", a->name, "<name> of the traverse in the output (default <traverse>_<camera>)");
  cmd->add_option("--vlad-clusters", a->vlad.num_clusters, "VLAD K for imgGlobalDesc (default 64)");
  cmd->add_option("--vlad-traverse", a->vlad_traverse,
                  "Learn the VLAD codebook on this traverse (e.g. the reference) so exported "
                  "descriptors of several traverses are comparable (default: the exported traverse)");
  cmd->add_option("--vlad-camera", a->vlad_camera, "Camera of --vlad-traverse (default front)");
  a->features.Add(cmd);
  cmd->callback([a] {
    CheckOutputFolder(a->out, "janus export --output", "output root", /*from_file=*/false);
    if (a->format != "seq2single")
      JANUS_INPUT_ERROR("janus export --format '" << a->format << "': only seq2single is supported");
    TraverseSource s;
    s.dataset = a->dataset;
    s.traverse = a->traverse;
    s.camera = a->camera;
    LoadOptions lo;
    lo.features = a->features.Resolve();
    lo.store_root = a->features.store;
    lo.load_depth = false;
    const auto t = LoadTraverse(s, lo);
    const std::string name = a->name.empty() ? a->traverse + "_" + a->camera : a->name;
    std::unique_ptr<Vlad> codebook;
    if (!a->vlad_traverse.empty()) {
      TraverseSource v = s;
      v.traverse = a->vlad_traverse;
      v.camera = a->vlad_camera;
      const auto vt = LoadTraverse(v, lo);
      codebook = std::make_unique<Vlad>(Vlad::Train(vt->match.tensors, a->vlad));
    }
    ExportSeq2Single(*t, a->out, name, a->vlad, codebook.get());
    std::cout << "exported " << t->match.num_frames() << " frames as '" << name << "' -> " << a->out << "\n";
  });
}

}  // namespace janus::apps
