#include "ban/recover/model_pick.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "../io/text.hpp"
#include "library_dir.hpp"

namespace ban {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> default_dirs() {
  std::vector<std::string> dirs;
  if (const std::string lib = detail::library_dir(); !lib.empty()) {
    // The shipped joint models, then the shipped marker models (models/markers).
    for (const fs::path& root :
         {fs::path(lib) / BAN_DATA_RELATIVE / "models", fs::path(lib) / ".." / "share" / "ban" / "models"}) {
      dirs.push_back(root.lexically_normal().string());
      dirs.push_back((root / "markers").lexically_normal().string());
    }
  }
  if (const char* env = std::getenv("BAN_MODEL_PATH"); env && *env) {
    std::string list = env;
    for (std::size_t start = 0; start <= list.size();) {
      const std::size_t colon = std::min(list.find(':', start), list.size());
      if (colon > start) dirs.push_back(list.substr(start, colon - start));
      start = colon + 1;
    }
  }
  return dirs;
}

// Joints of `model` the clip lacks, and clip joints the model lacks, for the message.
std::string difference(const Motion& clip, const InstalledModel& model) {
  const std::set<std::string> have(clip.skeleton.names().begin(), clip.skeleton.names().end());
  std::size_t missing = 0;
  std::string first;
  for (const std::string& j : model.skeleton.names()) {
    if (have.count(j)) continue;
    if (missing++ < 4) first += (first.empty() ? "" : ", ") + j;
  }
  const std::size_t n = model.skeleton.size();
  return std::to_string(n - missing) + " of its " + std::to_string(n) + " joints found" +
         (missing ? " (missing " + first + (missing > 4 ? ", ..." : "") + ")" : "");
}

}  // namespace

ModelCard read_model_card(const std::string& model_path) {
  ModelCard card;
  const fs::path file = fs::path(model_path).replace_extension(".card.json");
  if (!fs::exists(file)) return card;
  card.file = file.string();
  try {
    const nlohmann::json c = nlohmann::json::parse(io::detail::read_file_bytes(card.file));
    if (!c.is_object()) throw ParseError("model card: not a JSON object", card.file);
    card.name = c.value("name", "");
    card.data = c.value("data", "");
    card.licence = c.value("licence", "");
    card.held_out = c.value("held_out", "");
    card.clip_fills = c.value("clip_fills", false);
    if (c.contains("ban_prior")) {
      const auto& p = c.at("ban_prior");
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        throw ParseError("model card: \"ban_prior\" must be [metres, metres per second]", card.file);
      const double a = p[0].get<double>(), b = p[1].get<double>();
      if (!(std::isfinite(a) && std::isfinite(b) && a > 0 && b >= 0))
        throw ParseError("model card: \"ban_prior\" must be finite, metres > 0, metres per second >= 0", card.file);
      card.ban_prior_metres = a;
      card.ban_prior_metres_per_second = b;
    }
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(std::string("model card: ") + e.what(), card.file);
  }
  return card;
}

std::string model_tag(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  return stem.rfind("ban-", 0) == 0 ? stem.substr(4) : "";
}

InstalledModel describe_model_file(const std::string& path) {
  const fs::path file(path);
  InstalledModel m;
  m.tag = model_tag(path);
  m.ban = path;
  try {
    const nlohmann::json meta = nlohmann::json::parse(read_checkpoint_section(path, "meta"));
    m.skeleton = Skeleton(meta.at("skeleton").at("names").get<std::vector<std::string>>(),
                          meta.at("skeleton").at("parents").get<std::vector<int>>());
    m.fps = meta.value("fps", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(std::string("model meta section: ") + e.what(), path);
  } catch (const ArgumentError& e) {
    throw CheckpointError(std::string("model skeleton: ") + e.message(), path);
  }
  // The card is the file's own (MODEL.card.json), whatever its name; the members beside it are
  // found by the set's tag, which only a ban-TAG.pt name has.
  m.card = read_model_card(path);
  if (m.tag.empty()) return m;
  const fs::path dir = file.parent_path();
  if (const fs::path lstm = dir / "baselines" / ("lstm-" + m.tag + ".pt"); fs::exists(lstm)) m.lstm = lstm.string();
  if (const fs::path dict = dir / ("sr-l1-" + m.tag + ".json"); fs::exists(dict)) m.dictionary = dict.string();
  return m;
}

std::vector<InstalledModel> installed_models(const std::vector<std::string>& dirs) {
  std::vector<InstalledModel> out;
  std::set<std::string> tags, seen_dirs;
  for (const std::string& d : dirs.empty() ? default_dirs() : dirs) {
    std::error_code ec;
    const fs::path dir = fs::weakly_canonical(d, ec);
    if (ec || !fs::is_directory(dir) || !seen_dirs.insert(dir.string()).second) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.size() > 7 && name.rfind("ban-", 0) == 0 && e.path().extension() == ".pt")
        files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      const std::string tag = model_tag(f.string());
      if (tags.insert(tag).second) out.push_back(describe_model_file(f.string()));
    }
  }
  return out;
}

ModelPick pick_model(const Motion& clip, const std::vector<InstalledModel>& models) {
  ModelPick pick;
  for (const InstalledModel& m : models) {
    if (clip.skeleton.names() != m.skeleton.names()) continue;
    pick.model = m;
    pick.message = m.tag + " (" + fs::path(m.ban).filename().string() + "): the clip's joints are its joints";
    return pick;
  }
  std::string why_not;
  for (const InstalledModel& m : models) {
    std::string why;
    if (auto map = map_onto_model(clip, m.skeleton, &why)) {
      pick.model = m;
      pick.by_convention = true;
      pick.message = m.tag + " (" + fs::path(m.ban).filename().string() +
                     "): " + (map->convention ? "through the naming convention" : "its joints in another order");
      return pick;
    }
    why_not += (why_not.empty() ? "" : "; ") + m.tag + ": " + difference(clip, m);
  }
  pick.message = models.empty() ? "no model is installed"
                                : "no installed model fits the clip's " + std::to_string(clip.joints()) + " joints (" +
                                      why_not + ")";
  return pick;
}

}  // namespace ban
