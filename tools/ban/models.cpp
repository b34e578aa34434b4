// `ban models [--dir DIR]...`: the model files installed with libban (share/ban/models) and in
// any other folder given, each with its architecture, skeleton (and the naming convention it
// follows), frame rate, training, data, licence and held-out headline (from MODEL.card.json).
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/recover.hpp"
#include "ban/recover/model_pick.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "commands.hpp"

namespace ban::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<fs::path> model_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".pt") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string text(const json& j, const char* key, const std::string& otherwise = "-") {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : otherwise;
}

void describe_model(const fs::path& path, const fs::path& root) {
  const json meta = json::parse(read_checkpoint_section(path.string(), "meta"));
  const std::vector<std::string> joints = meta.at("skeleton").at("names").get<std::vector<std::string>>();
  const auto ranked = rank_conventions(joints);
  const std::string naming =
      ranked.empty() ? "-" : (ranked.front().recognised() ? ranked.front().convention->name : "unrecognised");
  fmt::print("{}\n", fs::relative(path, root).string());
  fmt::print("  network:   {} ({} joints, {} naming), {:g} fps, window {}\n", text(meta, "architecture", "ban"),
             joints.size(), naming, meta.value("fps", 0.0), meta.value("window", 0));
  const json& t = meta.value("training", json::object());
  if (t.contains("steps")) {
    fmt::print("  training:  {} steps, {:.0f} min; validation mean RMSE {:.2f} cm\n", t.value("steps", 0),
               t.value("seconds", 0.0) / 60.0, t.value("val_mean_rmse_cm", 0.0));
  }
  if (const ModelCard card = read_model_card(path.string()); !card.file.empty()) {
    auto shown = [](const std::string& s) { return s.empty() ? std::string("-") : s; };
    fmt::print("  data:      {}\n  licence:   {}\n  held out:  {}\n", shown(card.data), shown(card.licence),
               shown(card.held_out));
  } else {
    fmt::print("  data:      {} (no card)\n", text(t, "data"));
  }
}

}  // namespace

void add_models_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "models", "List the installed models: network, skeleton, fps, training, data, licence, held-out headline");
  auto dirs = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--dir", *dirs, "also list the models in this folder (repeatable)");
  cmd->callback([dirs] {
    std::vector<fs::path> roots{fs::path(Recoverer::shipped_model_path("ban-cmu31.pt")).parent_path()};
    for (const auto& d : *dirs) {
      if (!fs::is_directory(d)) throw IoError("not a folder", d);
      roots.emplace_back(d);
    }
    for (const fs::path& root : roots) {
      fmt::print("# {}\n", fs::canonical(root).string());
      for (const fs::path& p : model_files(root)) {
        try {
          describe_model(p, root);
        } catch (const json::exception& e) {
          throw CheckpointError(std::string("model metadata is not what libban writes: ") + e.what(), p.string());
        }
      }
    }
  });
}

}  // namespace ban::cli
