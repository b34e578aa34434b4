#include "ban/eval.hpp"

#include <algorithm>
#include <ATen/ATen.h>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "ban/error.hpp"
#include "ban/fill/default_fill.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/lrmc.hpp"
#include "ban/fill/pca.hpp"
#include "ban/fill/rigid_body.hpp"
#include "ban/recover/model_pick.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "ban/motion_tensor.hpp"
#include "ban/plot/svg.hpp"
#include "ban/recover.hpp"
#include "ban/util/atomic_file.hpp"

namespace ban {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

std::string fmt2(double v) {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string fmt3(double v) {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

struct Accum {
  MetricsAccumulator acc;
  double seconds = 0;
  bool used = false;
};

}  // namespace

const EvalCell* EvalResult::find(const std::string& method, const std::string& protocol,
                                 const std::string& activity) const {
  for (const auto& c : cells)
    if (c.method == method && c.protocol == protocol && c.activity == activity) return &c;
  return nullptr;
}

std::string baseline_model_path(const std::string& name, const std::string& baseline_dir, const std::string& tag) {
  if (name != "lstm" && name != "fcnn") throw ArgumentError("'" + name + "' is not a learned baseline (lstm, fcnn)");
  const std::string file = name + "-" + (tag.empty() ? std::string("cmu31") : tag) + ".pt";
  if (baseline_dir.empty()) return Recoverer::shipped_model_path("baselines/" + file);
  const fs::path p = fs::path(baseline_dir) / file;
  if (!fs::exists(p)) throw IoError("no " + name + " baseline model", p.string());
  return p.string();
}

namespace {
// The model set's tag of a BAN model file: "cmu31" for none (the shipped model) or a file not
// named ban-<tag>.pt.
std::string set_tag(const std::string& model_path) {
  const std::string tag = model_path.empty() ? std::string() : model_tag(model_path);
  return tag.empty() ? "cmu31" : tag;
}

// A filler under another name (the network alone, next to the product's "ban").
class RenamedFiller : public GapFiller {
 public:
  RenamedFiller(std::string name, std::shared_ptr<GapFiller> inner)
      : name_(std::move(name)), inner_(std::move(inner)) {}
  std::string name() const override { return name_; }
  Motion fill(const Motion& damaged) const override { return inner_->fill(damaged); }

 private:
  std::string name_;
  std::shared_ptr<GapFiller> inner_;
};
}  // namespace

SrL1Filler sr_l1_from_manifest(const std::string& data_dir, const SrL1Options& options) {
  const io::Manifest manifest = io::read_manifest(io::find_manifest_dir(data_dir));
  std::vector<Motion> training;
  const std::string format = io::main_format(manifest);
  for (const auto& e : manifest.entries) {
    if (e.split == "train" && e.format == format) training.push_back(io::read_entry(manifest, e, Unit::Centimetre));
  }
  if (training.empty()) {
    throw DataError("method sr-l1 builds its dictionary from the manifest's training clips, and it has no " + format +
                        " clip with split 'train'",
                    manifest.root);
  }
  return SrL1Filler(training, options);  // subsampled to options.max_atoms poses
}

namespace {

// A model set's members, with the retrained ones of baseline_dir (lstm-<tag>.pt, sr-l1-<tag>.json)
// where they exist.
InstalledModel with_baselines(InstalledModel m, const std::string& baseline_dir) {
  if (baseline_dir.empty()) return m;
  const fs::path lstm = fs::path(baseline_dir) / ("lstm-" + m.tag + ".pt");
  const fs::path dictionary = fs::path(baseline_dir) / ("sr-l1-" + m.tag + ".json");
  if (fs::exists(lstm)) m.lstm = lstm.string();
  if (fs::exists(dictionary)) m.dictionary = dictionary.string();
  return m;
}

// No model file given: each clip gets the filler of the installed model set its skeleton fits
// (pick_model, as `ban recover` picks), or `fallback` when none fits (no fallback: a
// SkeletonError naming the clip and why no set fits). One filler per set, made on first use by
// `make` (a set's networks load once).
class PickedSetFiller : public GapFiller {
 public:
  using Make = std::function<std::shared_ptr<GapFiller>(const InstalledModel&)>;
  // fallback_tag: the set `fallback` already is (its filler is not made twice).
  PickedSetFiller(std::string name, Make make, std::shared_ptr<GapFiller> fallback,
                  const std::string& fallback_tag = {})
      : name_(std::move(name)), make_(std::move(make)), fallback_(std::move(fallback)), sets_(installed_models()) {
    if (fallback_ && !fallback_tag.empty()) made_[fallback_tag] = fallback_;
  }
  std::string name() const override { return name_; }
  Motion fill(const Motion& damaged) const override { return filler_for(damaged).fill(damaged); }

 private:
  const GapFiller& filler_for(const Motion& clip) const {
    const ModelPick pick = pick_model(clip, sets_);
    // A clip picked through its naming convention is not in the model's joint order; eval's
    // clips come from readers that name them as the model does, so it takes the fallback.
    const bool fits = pick.model && pick.model->skeleton.names() == clip.skeleton.names();
    if (!fits && fallback_) return *fallback_;
    if (!fits) throw SkeletonError("method " + name_ + ": no installed model fits the clip: " + pick.message);
    std::lock_guard<std::mutex> lock(mutex_);
    std::shared_ptr<GapFiller>& f = made_[pick.model->tag];
    if (!f) f = make_(*pick.model);
    return *f;
  }
  std::string name_;
  Make make_;
  std::shared_ptr<GapFiller> fallback_;
  std::vector<InstalledModel> sets_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, std::shared_ptr<GapFiller>> made_;
};

// ensemble and auto: the model set of s.model_path, or without one the set each clip fits (the
// classical ensemble when none does); baseline_dir's retrained members replace the set's own.
std::shared_ptr<GapFiller> default_fill(const FillerSources& s, bool pick_best) {
  DefaultFillOptions o;
  if (s.boundary_blend_seconds) o.ban.boundary_blend_seconds = *s.boundary_blend_seconds;
  o.ban.model_path = s.model_path;
  o.ensemble.pick_best = pick_best;
  const std::string name = pick_best ? "auto" : "ensemble";
  InstalledModel own;  // the retrained members of the given set (cmu31 when none is given)
  own.tag = set_tag(s.model_path);
  own = with_baselines(own, s.baseline_dir);
  DefaultFillOptions given_options = o;
  given_options.lstm_model = own.lstm;
  given_options.dictionary = own.dictionary;
  auto given = std::make_shared<DefaultFiller>(given_options);  // a clip no set fits: the classical ensemble
  if (s.model_path.empty()) {
    auto make = [o, dir = s.baseline_dir](const InstalledModel& m) -> std::shared_ptr<GapFiller> {
      return std::make_shared<DefaultFiller>(with_baselines(m, dir), o);
    };
    return std::make_shared<PickedSetFiller>(name, make, given, "cmu31");
  }
  if (!pick_best) return given;
  return std::make_shared<RenamedFiller>(name, given);
}

// ban (with the blend) and ban-network (the network alone).
std::shared_ptr<GapFiller> ban_filler(const FillerSources& s, bool network_only) {
  RecoverOptions o;
  if (s.boundary_blend_seconds) o.boundary_blend_seconds = *s.boundary_blend_seconds;
  o.model_path = s.model_path;
  if (network_only) o.boundary_blend_seconds = 0.0;
  auto make = [o, network_only](const std::string& path) -> std::shared_ptr<GapFiller> {
    RecoverOptions with = o;
    with.model_path = path;
    auto r = std::make_shared<Recoverer>(with);
    if (!network_only) return r;
    return std::make_shared<RenamedFiller>("ban-network", r);
  };
  auto shipped = make(s.model_path);  // the shipped CMU-31 model when none is given
  if (!s.model_path.empty()) return shipped;
  return std::make_shared<PickedSetFiller>(
      shipped->name(), [make](const InstalledModel& m) { return make(m.ban); }, shipped, "cmu31");
}

// lstm and fcnn as published: the network alone; without a BAN model file given, the set each
// clip fits (its <name>-<tag>.pt in baseline_dir or the shipped baselines).
std::shared_ptr<GapFiller> baseline_filler(const std::string& name, const FillerSources& s) {
  auto make = [name, dir = s.baseline_dir](const std::string& tag) -> std::shared_ptr<GapFiller> {
    RecoverOptions o;
    o.boundary_blend_seconds = 0.0;
    o.model_path = baseline_model_path(name, dir, tag);
    auto filler = std::make_shared<Recoverer>(o);
    if (filler->name() != name) {
      throw ArgumentError("method '" + name + "' got a model file of architecture '" + filler->name() + "'",
                          o.model_path);
    }
    return filler;
  };
  if (!s.model_path.empty()) return make(set_tag(s.model_path));
  // Without a BAN model: CMU-31's file now (its architecture checked) when it exists, the set
  // of each clip's skeleton on first use.
  std::shared_ptr<GapFiller> cmu;
  try {
    cmu = make("cmu31");
  } catch (const IoError&) {
  }
  return std::make_shared<PickedSetFiller>(
      name, [make](const InstalledModel& m) { return make(m.tag); }, cmu, "cmu31");
}

}  // namespace

std::shared_ptr<GapFiller> make_filler(const std::string& name, const FillerSources& s) {
  if (name == "linear") return std::make_shared<LinearFiller>();
  if (name == "spline") return std::make_shared<SplineFiller>();
  if (name == "lrmc") return std::make_shared<LrmcFiller>();
  if (name == "pca") return std::make_shared<PcaFiller>();
  if (name == "rigid-body") return std::make_shared<RigidBodyFiller>();
  if (name == "pattern") return std::make_shared<PatternFiller>();
  if (name == "sr-l1") {
    if (s.data_dir.empty()) return std::make_shared<SrL1Filler>();
    return std::make_shared<SrL1Filler>(sr_l1_from_manifest(s.data_dir));
  }
  if (name == "ban" || name == "ban-network") return ban_filler(s, name == "ban-network");
  if (name == "ensemble" || name == "auto") return default_fill(s, name == "auto");
  if (name == "lstm" || name == "fcnn") return baseline_filler(name, s);
  throw ArgumentError(
      "unknown method '" + name +
      "' (available: ensemble, auto, linear, spline, lrmc, sr-l1, pca, rigid-body, pattern, ban, ban-network, lstm, "
      "fcnn)");
}

std::vector<std::string> expand_protocol_groups(const std::vector<std::string>& list) {
  static const std::map<std::string, std::vector<std::string>> groups{
      {"long-gap", {"long-gap:0.5", "long-gap:1", "long-gap:1.5", "long-gap:2"}},
      {"random", {"random:0.1", "random:0.2", "random:0.3", "random:0.4"}},
      {"extremity", {"extremity:0.5", "extremity:1", "extremity:1.5", "extremity:2"}},
      {"long-random", {"long-random:0.1", "long-random:0.2", "long-random:0.3", "long-random:0.4"}},
      {"limb", {"limb:0.5", "limb:1", "limb:2"}}};
  std::vector<std::string> out;
  for (const std::string& p : list) {
    if (p == "hard") {
      for (const char* g : {"extremity", "long-random", "limb"})
        out.insert(out.end(), groups.at(g).begin(), groups.at(g).end());
    } else if (auto it = groups.find(p); it != groups.end()) {
      out.insert(out.end(), it->second.begin(), it->second.end());
    } else {
      out.push_back(p);
    }
  }
  return out;
}

std::vector<std::string> available_methods(const std::string& model_path, const std::string& baseline_dir) {
  std::vector<std::string> m{"linear", "spline", "lrmc", "sr-l1", "pca", "rigid-body", "pattern"};
  bool have_model = !model_path.empty();
  if (!have_model) {
    try {
      (void)Recoverer::default_model_path();
      have_model = true;
    } catch (const Error&) {
    }
  }
  if (have_model) m.push_back("ban");
  if (have_model) {
    try {
      (void)baseline_model_path("lstm", baseline_dir, set_tag(model_path));
      (void)Recoverer::shipped_model_path("sr-l1-" + set_tag(model_path) + ".json");
      m.insert(m.begin(), "ensemble");
    } catch (const Error&) {
    }
  }
  for (const char* baseline : {"lstm", "fcnn"}) {
    try {
      (void)baseline_model_path(baseline, baseline_dir, set_tag(model_path));
      m.push_back(baseline);
    } catch (const Error&) {
    }
  }
  return m;
}

Motion turn_about_x(Motion m, double degrees) {
  if (degrees == 0.0) return m;
  const double r = degrees * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
  for (std::size_t i = 0; i + 2 < m.positions.size(); i += 3) {
    const double y = m.positions[i + 1], z = m.positions[i + 2];
    m.positions[i + 1] = c * y - s * z;
    m.positions[i + 2] = s * y + c * z;
  }
  return m;
}

EvalResult evaluate(const EvalOptions& options, const std::vector<std::shared_ptr<GapFiller>>& methods,
                    const std::function<void(const std::string&)>& progress) {
  if (methods.empty()) throw ArgumentError("eval: no methods");
  if (options.repeats <= 0) throw ArgumentError("eval: repeats must be positive");
  const auto started = std::chrono::steady_clock::now();
  const io::Manifest manifest = io::read_manifests(io::find_manifest_dir(options.data_dir), options.manifests);
  std::vector<MaskProtocol> protocols;
  for (const auto& p : options.protocols) protocols.push_back(parse_mask_protocol(p));

  EvalResult result;
  for (const auto& m : methods) result.methods.push_back(m->name());
  for (const auto& p : protocols) result.protocols.push_back(to_string(p));
  std::map<std::tuple<std::string, std::string, std::string>, Accum> acc;
  std::set<std::string> activities;
  std::set<std::string> strip_done;
  std::size_t clips = 0;
  const std::string format = io::main_format(manifest);  // one skeleton layout, as in training
  for (const io::ManifestEntry& e : manifest.entries) {
    if (e.split != options.split || e.format != format) continue;
    if (options.max_clips > 0 && clips >= options.max_clips) break;
    ++clips;
    const Motion truth = turn_about_x(io::read_entry(manifest, e, Unit::Centimetre), options.turn_degrees);
    activities.insert(e.activity);
    for (std::size_t p = 0; p < protocols.size(); ++p) {
      const MaskProtocol& protocol = protocols[p];
      if ((protocol.kind == MaskProtocol::Kind::LongGap || protocol.kind == MaskProtocol::Kind::Extremity ||
           protocol.kind == MaskProtocol::Kind::Limb) &&
          std::lround(protocol.seconds * truth.fps) >= static_cast<long>(truth.frames())) {
        continue;  // the clip is not longer than the gap
      }
      ++result.clips_per_protocol[result.protocols[p]];
      for (int r = 0; r < options.repeats; ++r) {
        const std::uint64_t seed = mix(options.seed, mix(hash(e.path), mix(p, static_cast<std::uint64_t>(r))));
        const Motion damaged = apply_mask(truth, make_mask(protocol, truth, seed));
        std::vector<plot::StripRow> strip;
        const bool want_strip = options.strips && !options.out_dir.empty() && r == 0 &&
                                protocol.kind == MaskProtocol::Kind::LongGap &&
                                std::abs(protocol.seconds - 1.0) < 1e-9 && !strip_done.count(e.activity);
        if (want_strip) strip = {{"ground truth", truth, {}}, {"damaged", damaged, {}}};
        for (const auto& method : methods) {
          const auto t0 = std::chrono::steady_clock::now();
          const Motion filled = method->fill(damaged);
          const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          for (const std::string& act : {e.activity, std::string("all")}) {
            Accum& a = acc[{method->name(), result.protocols[p], act}];
            if (!a.used) {
              a.acc = MetricsAccumulator(truth.skeleton);
              a.used = true;
            }
            a.acc.add(truth, filled, damaged);
            a.seconds += dt;
          }
          if (want_strip) {
            std::vector<std::uint8_t> hl(damaged.observed.size());
            for (std::size_t i = 0; i < hl.size(); ++i) hl[i] = damaged.observed[i] ? 0 : 1;
            strip.push_back({method->name(), filled, hl});
          }
        }
        if (want_strip) {
          strip_done.insert(e.activity);
          // Frames around the gap.
          const std::size_t J = truth.joints();
          std::size_t first = truth.frames(), last = 0;
          for (std::size_t i = 0; i < damaged.observed.size(); ++i)
            if (!damaged.observed[i]) {
              first = std::min(first, i / J);
              last = std::max(last, i / J);
            }
          plot::StripOptions so;
          so.title = e.clip + " (" + e.activity + "), one joint missing for 1 s; recovered joints in green";
          const std::size_t a = first > 15 ? first - 15 : 0, b = std::min(truth.frames() - 1, last + 15);
          for (std::size_t k = 0; k < 8; ++k) so.frames.push_back(a + k * (b - a) / 7);
          fs::create_directories(options.out_dir);
          plot::write_svg((fs::path(options.out_dir) / ("strip-" + e.clip + ".svg")).string(),
                          plot::skeleton_strip(strip, so));
        }
      }
    }
    if (progress) progress(e.clip);
  }
  if (clips == 0) throw DataError("eval: no clips in split '" + options.split + "'", manifest.root);
  result.activities.assign(activities.begin(), activities.end());
  result.activities.push_back("all");
  for (const auto& method : result.methods)
    for (const auto& protocol : result.protocols)
      for (const auto& act : result.activities) {
        auto it = acc.find({method, protocol, act});
        if (it == acc.end()) continue;
        result.cells.push_back({method, protocol, act, it->second.acc.total(), it->second.seconds});
      }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!options.out_dir.empty()) write_eval_outputs(result, options.out_dir);
  return result;
}

namespace {

std::vector<std::string> protocols_of(const EvalResult& r, MaskProtocol::Kind kind) {
  std::vector<std::string> out;
  for (const auto& p : r.protocols)
    if (parse_mask_protocol(p).kind == kind) out.push_back(p);
  return out;
}

std::string header_value(const std::string& protocol) {
  const MaskProtocol p = parse_mask_protocol(protocol);
  char b[32];
  if (p.kind == MaskProtocol::Kind::LongGap || p.kind == MaskProtocol::Kind::Extremity ||
      p.kind == MaskProtocol::Kind::Limb)
    std::snprintf(b, sizeof b, "%g ms", p.seconds * 1000);
  else
    std::snprintf(b, sizeof b, "%g %%", p.ratio * 100);
  return b;
}

std::string grid(const EvalResult& r, const std::vector<std::string>& cols, bool bone) {
  std::ostringstream s;
  s << "| activity | method |";
  for (const auto& c : cols) s << " " << header_value(c) << " |";
  s << "\n|---|---|";
  for (std::size_t i = 0; i < cols.size(); ++i) s << "---:|";
  s << "\n";
  for (const auto& act : r.activities) {
    for (const auto& m : r.methods) {
      s << "| " << act << " | " << m << " |";
      for (const auto& c : cols) {
        const EvalCell* cell = r.find(m, c, act);
        s << " " << (cell ? (bone ? fmt3(cell->scores.bone_length_error) : fmt2(cell->scores.rmse)) : "–") << " |";
      }
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace

std::string table1_markdown(const EvalResult& r) {
  return "RMSE (cm) over the missing entries, one joint missing for the given time (Table 1 analogue).\n\n" +
         grid(r, protocols_of(r, MaskProtocol::Kind::LongGap), false);
}

std::string table2_markdown(const EvalResult& r) {
  std::vector<std::string> cols;
  for (const auto& p : protocols_of(r, MaskProtocol::Kind::RandomJoints))
    if (std::abs(parse_mask_protocol(p).ratio - 0.4) < 1e-9) cols.push_back(p);
  return "Bone-length error (cm, eq. 11) with 40 % of joints missing in gaps (Table 2 analogue).\n\n" +
         grid(r, cols, true);
}

std::string fig4_markdown(const EvalResult& r) {
  return "RMSE (cm) against the share of joints missing (Fig. 4 analogue).\n\n" +
         grid(r, protocols_of(r, MaskProtocol::Kind::RandomJoints), false);
}

std::string extremity_markdown(const EvalResult& r) {
  return "RMSE (cm) over the missing entries, one knee, ankle, elbow or wrist missing for the given time.\n\n" +
         grid(r, protocols_of(r, MaskProtocol::Kind::Extremity), false);
}

std::string long_random_markdown(const EvalResult& r) {
  return "RMSE (cm) against the share of joints missing, each chosen joint missing in 1 s stretches for most of "
         "the clip (mode 70 %, at most 95 %).\n\n" +
         grid(r, protocols_of(r, MaskProtocol::Kind::LongRandom), false);
}

std::string limb_markdown(const EvalResult& r) {
  return "RMSE (cm) over the missing entries, one limb segment (a forearm and hand, a shin and foot, the neck and "
         "head: every joint of it) missing for the given time.\n\n" +
         grid(r, protocols_of(r, MaskProtocol::Kind::Limb), false);
}

std::string tables_markdown(const EvalResult& r) {
  using Kind = MaskProtocol::Kind;
  const bool random40 = std::any_of(r.protocols.begin(), r.protocols.end(), [](const std::string& p) {
    const MaskProtocol m = parse_mask_protocol(p);
    return m.kind == Kind::RandomJoints && std::abs(m.ratio - 0.4) < 1e-9;
  });
  std::ostringstream md;
  if (!protocols_of(r, Kind::LongGap).empty()) md << "## Table 1\n\n" << table1_markdown(r) << "\n";
  if (random40) md << "## Table 2\n\n" << table2_markdown(r) << "\n";
  if (!protocols_of(r, Kind::RandomJoints).empty()) md << "## Fig. 4\n\n" << fig4_markdown(r) << "\n";
  if (!protocols_of(r, Kind::Extremity).empty()) md << "## Extremity gaps\n\n" << extremity_markdown(r) << "\n";
  if (!protocols_of(r, Kind::LongRandom).empty()) md << "## Long random gaps\n\n" << long_random_markdown(r) << "\n";
  if (!protocols_of(r, Kind::Limb).empty()) md << "## Limb segments\n\n" << limb_markdown(r) << "\n";
  return md.str();
}

std::string to_csv(const EvalResult& r) {
  std::ostringstream s;
  s << "method,protocol,activity,rmse_cm,mean_position_error_cm,bone_length_error_cm,bone_error_cm,entries,frames,"
       "seconds\n";
  for (const auto& c : r.cells) {
    s << c.method << "," << c.protocol << "," << c.activity << "," << c.scores.rmse << ","
      << c.scores.mean_position_error << "," << c.scores.bone_length_error << "," << c.scores.bone_error << ","
      << c.scores.entries << "," << c.scores.frames << "," << c.seconds << "\n";
  }
  return s.str();
}

std::string to_json(const EvalResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json cells = json::array();
  for (const auto& c : r.cells) {
    cells.push_back({{"method", c.method},
                     {"protocol", c.protocol},
                     {"activity", c.activity},
                     {"rmse_cm", num(c.scores.rmse)},
                     {"mean_position_error_cm", num(c.scores.mean_position_error)},
                     {"bone_length_error_cm", num(c.scores.bone_length_error)},
                     {"bone_error_cm", num(c.scores.bone_error)},
                     {"entries", c.scores.entries},
                     {"seconds", c.seconds}});
  }
  return json{{"methods", r.methods},       {"protocols", r.protocols},
              {"activities", r.activities}, {"clips_per_protocol", r.clips_per_protocol},
              {"seconds", r.seconds},       {"cells", cells}}
      .dump(1);
}

void write_eval_outputs(const EvalResult& r, const std::string& dir) {
  fs::create_directories(dir);
  std::ostringstream md;
  md << "# Evaluation\n\nClips per protocol: ";
  for (const auto& [p, n] : r.clips_per_protocol) md << p << " " << n << "; ";
  md << "wall time " << fmt2(r.seconds) << " s.\n\n" << tables_markdown(r);
  write_file_atomic((fs::path(dir) / "results.md").string(), md.str());
  write_file_atomic((fs::path(dir) / "results.csv").string(), to_csv(r));
  write_file_atomic((fs::path(dir) / "results.json").string(), to_json(r));
  for (const auto kind : {MaskProtocol::Kind::LongGap, MaskProtocol::Kind::RandomJoints}) {
    const auto cols = protocols_of(r, kind);
    if (cols.empty()) continue;
    std::vector<plot::Series> series;
    for (const auto& m : r.methods) {
      plot::Series sr{m, {}, {}};
      for (const auto& c : cols) {
        const MaskProtocol p = parse_mask_protocol(c);
        sr.x.push_back(kind == MaskProtocol::Kind::LongGap ? p.seconds : p.ratio * 100);
        const EvalCell* cell = r.find(m, c, "all");
        sr.y.push_back(cell ? cell->scores.rmse : std::nan(""));
      }
      series.push_back(sr);
    }
    const bool gap = kind == MaskProtocol::Kind::LongGap;
    plot::PlotOptions po{gap ? "RMSE against missing time (one joint)" : "RMSE against share of joints missing",
                         gap ? "missing time (s)" : "joints missing (%)", "RMSE (cm)"};
    plot::write_svg((fs::path(dir) / (gap ? "rmse_vs_time.svg" : "rmse_vs_ratio.svg")).string(),
                    plot::line_plot(series, po));
  }
}

}  // namespace ban
