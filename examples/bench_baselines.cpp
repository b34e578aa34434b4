// bench_baselines: RMSE and time of the classical gap fillers (linear, spline, LRMC, SR-L1,
// PCA) on real clips, for docs/baselines.md. Loads each clip (cm), damages it with a seeded
// protocol (ban::make_mask), fills it with every method and scores the missing entries.
//
//   bench_baselines [--data DIR] [--protocol long-gap|random:0.4|...] [--seed N]
//                   [--train-clips N] CLIP...      (CLIP = a manifest path, e.g. boxing/02_05.amc)
// SR-L1 runs twice: on the clip's own complete frames, and with a dictionary from up to
// --train-clips train-split clips of the same activity.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "ban/metrics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"RMSE and time of the classical gap fillers on real clips", "bench_baselines"};
  std::string data = ban::io::default_data_dir() + "/cmu", protocol_text = "long-gap";
  uint64_t seed = 1;
  std::size_t train_clips = 5;
  std::vector<std::string> clips;
  app.add_option("--data", data, "Folder holding manifest.tsv");
  app.add_option("--protocol", protocol_text, "Damage protocol (ban::parse_mask_protocol)");
  app.add_option("--seed", seed, "Mask seed");
  app.add_option("--train-clips", train_clips, "Training clips for SR-L1's dictionary");
  app.add_option("clips", clips, "Clips (manifest paths)")->required();
  ban::LrmcOptions lrmc;
  ban::PcaFillerOptions pca;
  ban::SrL1Options srl1;
  app.add_option("--lrmc-mu", lrmc.mu_min_ratio, "LRMC mu_min_ratio");
  app.add_flag("--lrmc-centre", lrmc.centre, "LRMC: centre coordinates");
  app.add_option("--lrmc-segment", lrmc.segment_frames, "LRMC segment_frames");
  app.add_option("--pca-variance", pca.variance_kept, "PCA variance_kept");
  app.add_option("--pca-components", pca.components, "PCA components");
  app.add_option("--pca-min-complete", pca.min_complete_frames, "PCA min_complete_frames");
  app.add_option("--srl1-lambda", srl1.lambda, "SR-L1 lambda");
  app.add_option("--srl1-atoms", srl1.max_atoms, "SR-L1 max_atoms");
  app.add_flag("--srl1-debias", srl1.debias, "SR-L1 least-squares refit");
  CLI11_PARSE(app, argc, argv);
  try {
    const ban::io::Manifest manifest = ban::io::read_manifest(data);
    const ban::MaskProtocol protocol = ban::parse_mask_protocol(protocol_text);
    ban::io::LoadOptions load;
    load.unit = ban::Unit::Centimetre;
    std::printf("%-28s %6s %-10s %10s %9s\n", "clip", "frames", "method", "rmse_cm", "seconds");
    for (const std::string& path : clips) {
      const ban::io::ManifestEntry* entry = nullptr;
      for (const auto& e : manifest.entries)
        if (e.path == path) entry = &e;
      if (!entry) throw ban::ArgumentError("clip not in the manifest: " + path);
      const ban::Motion truth = ban::io::read_motion(manifest.root + "/" + path, load);
      const ban::Motion damaged = ban::apply_mask(truth, ban::make_mask(protocol, truth, seed));

      std::vector<ban::Motion> training;
      for (const auto& e : manifest.entries)
        if (training.size() < train_clips && e.split == "train" && e.activity == entry->activity)
          training.push_back(ban::io::read_motion(manifest.root + "/" + e.path, load));

      std::vector<std::unique_ptr<ban::GapFiller>> fillers;
      fillers.push_back(std::make_unique<ban::LinearFiller>());
      fillers.push_back(std::make_unique<ban::SplineFiller>());
      fillers.push_back(std::make_unique<ban::LrmcFiller>(lrmc));
      ban::LrmcOptions frame = lrmc;
      frame.representation = ban::LrmcOptions::Representation::Frame;
      fillers.push_back(std::make_unique<ban::LrmcFiller>(frame));
      fillers.push_back(std::make_unique<ban::PcaFiller>(pca));
      fillers.push_back(std::make_unique<ban::SrL1Filler>(srl1));
      std::vector<std::string> labels{"linear", "spline", "lrmc", "lrmc-frame", "pca", "sr-l1-own"};
      if (!training.empty()) {
        fillers.push_back(std::make_unique<ban::SrL1Filler>(training, srl1));
        labels.push_back("sr-l1-train");
      }
      for (std::size_t i = 0; i < fillers.size(); ++i) {
        const auto start = std::chrono::steady_clock::now();
        const ban::Motion out = fillers[i]->fill(damaged);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const ban::Scores s = ban::score(truth, out, damaged);
        std::printf("%-28s %6zu %-10s %10.4f %9.3f\n", path.c_str(), truth.frames(), labels[i].c_str(), s.rmse,
                    seconds);
        std::fflush(stdout);
      }
    }
  } catch (const ban::Error& e) {
    std::fprintf(stderr, "bench_baselines: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_baselines: %s\n", e.what());
    return 3;
  }
  return 0;
}
