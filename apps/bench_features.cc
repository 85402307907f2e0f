// janus bench features: frames per second of a feature backend at a given image size on
// seeded synthetic images, extracted the way the feature store does (frames in parallel
// over `threads` workers); for the learned backend also its model's global descriptor
// (what top-N retrieval computes per frame; from the image for image_halves and
// facade_colour heads).
#include <chrono>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "apps/bench_images.h"
#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/error.h"
#include "core/rng.h"
#include "matcher/feature_extractor.h"
#include "matcher/learned_features.h"
#include "matcher/parallel.h"

namespace janus::apps {

void RegisterBenchFeatures(CLI::App* bench) {
  struct Args : BenchImageArgs {
    FeatureFlags features;
  };
  auto a = std::make_shared<Args>();
  a->features.type = "learned";
  CLI::App* cmd = bench->add_subcommand("features", "Frames per second of a feature backend");
  a->features.Add(cmd);
  AddBenchImageOptions(cmd, a.get());
  cmd->callback([a] {
    CheckBenchImageArgs(*a, "bench features");
    const auto extractor = FeatureExtractor::Create(a->features.Resolve());
    const std::vector<cv::Mat> images = SeededBenchImages(a->width, a->height);
    extractor->Extract(images[0]);  // Warm-up (allocations, first-call initialisation).
    std::printf("bench features: %s, %dx%d, %d frames per run\n", extractor->ConfigString().c_str(),
                a->width, a->height, a->frames);
    for (int t : a->threads) {
      if (t < 1 || t > 256) JANUS_INPUT_ERROR("bench features: --threads values must be in [1, 256]");
      const auto t0 = std::chrono::steady_clock::now();
      ParallelFor(a->frames, t, [&](long i) { extractor->Extract(images[i % images.size()]); });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("  %d thread(s): %.1f frames/s (%.2f ms per frame)\n", t, a->frames / s, 1000 * s / a->frames);
    }
    const auto* learned = dynamic_cast<const LearnedFeatureExtractor*>(extractor.get());
    if (learned == nullptr) return;
    const LearnedModel& model = learned->model();
    // Given each image's tensor, as top-N retrieval is (the tensors are in the feature store).
    std::vector<DenseTensor> tensors;
    for (const cv::Mat& image : images) tensors.push_back(model.Extract(image));
    // Retrieval's descriptor (with any whitening) of each image.
    auto global = [&](long i) {
      const cv::Mat& image = images[i % images.size()];
      const TensorView view = tensors[i % images.size()].View();
      if (!model.GlobalFromImage()) return model.RetrievalDescriptor(model.Global(view), false);
      return model.RetrievalDescriptor(model.GlobalOfImage(image, &view), model.TooDark(image));
    };
    global(0);
    std::printf("bench features: global descriptor given the tensor (%s head, %d values%s)\n",
                model.info().global_head.c_str(), model.info().RetrievalDims(),
                model.info().HasWhitening() ? ", whitened" : "");
    for (int t : a->threads) {
      const auto t0 = std::chrono::steady_clock::now();
      ParallelFor(a->frames, t, [&](long i) { global(i); });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("  %d thread(s): %.1f frames/s (%.2f ms per frame)\n", t, a->frames / s, 1000 * s / a->frames);
    }
  });
}

}  // namespace janus::apps
