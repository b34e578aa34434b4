// Writes a small untrained BAN model for the CMU 31-joint skeleton (tests of the recovery
// facade and the C API need a model file without waiting for training).
// Usage: make_test_model OUT.pt
#include <torch/torch.h>

#include <cstdio>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/train/checkpoint.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_test_model OUT.pt\n");
    return 2;
  }
  try {
    torch::manual_seed(7);
    ban::ModelInfo info;
    info.skeleton = ban::cmu_skeleton();
    info.options =
        ban::BanModelOptions(93, 32).hidden_size(16).attention_size(16).dropout(0.0).mask_as_input(true).input_fill(
            ban::nn::InputFill::Linear);
    info.fps = 30.0;
    info.normaliser = ban::Normaliser(torch::zeros({31, 3}, torch::kFloat64), 10.0);
    info.training_json = R"({"note": "untrained test model"})";
    ban::BanModel model(info.options);
    ban::save_checkpoint(argv[1], info, model);
  } catch (const ban::Error& e) {
    std::fprintf(stderr, "make_test_model: %s\n", e.what());
    return 1;
  }
  return 0;
}
