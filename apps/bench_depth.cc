// janus bench depth: frames per second of the learned monocular depth (matcher/depth/
// depth_model.h) at a given image size on seeded synthetic images, frames in parallel over
// `threads` workers with one libtorch intra-op thread each, as the learned depth source runs.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "apps/bench_images.h"
#include "apps/commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "matcher/depth/depth_source.h"
#include "matcher/depth/depth_model.h"
#include "matcher/parallel.h"

namespace janus::apps {
namespace {

// CPU seconds (user + system) this process has used.
double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

void RegisterBenchDepth(CLI::App* bench) {
  struct Args : BenchImageArgs {
    std::string model = LearnedDepthOptions().model;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = bench->add_subcommand("depth", "Frames per second of the learned monocular depth");
  cmd->add_option("--model", a->model, "Depth model YAML (default models/janus-depth-v2.yaml)");
  AddBenchImageOptions(cmd, a.get());
  cmd->callback([a] {
    CheckBenchImageArgs(*a, "bench depth");
    LearnedDepthOptions lo;
    lo.model = a->model;
    UseOneTorchThreadPerCall();
    const auto model = DepthModel::Load(lo.ResolvedModel());
    const std::vector<cv::Mat> images = SeededBenchImages(a->width, a->height);
    model->Predict(images[0]);  // Warm-up (allocations, first-call initialisation).
    std::printf("bench depth: %s (weights %s, net input %dx%d), images %dx%d, %d frames per run\n",
                lo.ResolvedModel().c_str(), model->weights_id().c_str(), model->info().input_width,
                model->info().input_height, a->width, a->height, a->frames);
    for (int t : a->threads) {
      if (t < 1 || t > 256) JANUS_INPUT_ERROR("bench depth: --threads values must be in [1, 256]");
      const double c0 = ProcessCpuSeconds();
      const auto t0 = std::chrono::steady_clock::now();
      ParallelFor(a->frames, t, [&](long i) { model->Predict(images[i % images.size()]); });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu = ProcessCpuSeconds() - c0;
      // CPU time per frame tells what an idle core gives when the machine is shared (wall
      // time then includes the time other processes had the cores).
      std::printf("  %d thread(s): %.1f frames/s (%.2f ms per frame wall; %.2f ms CPU per frame, %.1f "
                  "frames/s per idle core)\n",
                  t, a->frames / s, 1000 * s / a->frames, 1000 * cpu / a->frames, a->frames / cpu);
    }
  });
}

}  // namespace janus::apps
