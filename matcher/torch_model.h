// What a janus model file (<name>.yaml description + <name>.pt libtorch weights) holds once
// loaded, whatever the network: the description, the torch module and the weights' size and
// hash. LearnedModel (matcher/learned_model.h) and DepthModel (matcher/depth/depth_model.h)
// are this plus their own Create, Load, Save and inference. Free of libtorch: Holder is
// defined where torch is included (learned_net.h, depth_net.h).
//
// Each model adds: static Create(info, seed), a freshly initialised network (seeded);
// static Load(yaml_path), the description and the weights it names (an InputError naming the
// file on any problem); Save(yaml_path), <yaml_path> and <stem>.pt beside it, each atomically
// (weights first).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace janus {

// How a model file was made: the `training:` map of its YAML, written by janus train and
// otherwise free text. The base of LearnedModelInfo and DepthModelInfo.
struct ModelProvenance {
  std::string janus_version;
  std::string command;                       // The exact training command.
  std::vector<std::string> training_worlds;  // World YAMLs of the training datasets.
  long steps = 0;                            // Optimiser steps done.
  double training_seconds = 0;               // Wall time of training.
  unsigned long long seed = 0;               // Training seed.
  std::string created;                       // UTC time the file was written.
};

template <class Info, class Holder>
class TorchModelFile {
 public:
  // The size + hash of the weights as recorded in the YAML ("" before Save/Load).
  const std::string& weights_id() const { return weights_id_; }
  const Info& info() const { return info_; }
  Info& mutable_info() { return info_; }
  Holder& holder() const { return *holder_; }

 protected:
  TorchModelFile() = default;
  ~TorchModelFile() = default;  // Instantiated by the model's destructor, where Holder is complete.
  Info info_;
  std::unique_ptr<Holder> holder_;
  std::string weights_id_;
};

}  // namespace janus
