#include "ban/metrics.hpp"

#include <cmath>

#include "ban/error.hpp"

namespace ban {

namespace {

double ratio(double sum, int64_t count) { return count > 0 ? sum / static_cast<double>(count) : Scores::kNone; }

}  // namespace

void MetricsAccumulator::Sums::add(const Sums& o) {
  squared += o.squared;
  distance += o.distance;
  bone_sum_error += o.bone_sum_error;
  bone_error += o.bone_error;
  entries += o.entries;
  frames += o.frames;
  bone_frames += o.bone_frames;
  bones += o.bones;
}

Scores MetricsAccumulator::Sums::scores() const {
  Scores s;
  s.rmse = entries > 0 ? std::sqrt(squared / (3.0 * static_cast<double>(entries))) : Scores::kNone;
  s.mean_position_error = ratio(distance, entries);
  s.bone_length_error = ratio(bone_sum_error, bone_frames);
  s.bone_error = ratio(bone_error, bones);
  s.entries = entries;
  s.frames = frames;
  s.bones = bones;
  return s;
}

MetricsAccumulator::MetricsAccumulator(Skeleton skeleton) : skeleton_(std::move(skeleton)), joints_(skeleton_.size()) {}

void MetricsAccumulator::add(std::size_t frames, const double* truth, const double* recovered, const std::uint8_t* kept,
                             const std::uint8_t* truth_observed, const std::string& label) {
  const std::size_t J = skeleton_.size();
  if (J == 0) throw ArgumentError("metrics: the accumulator has no skeleton");
  auto seen = [&](std::size_t f, std::size_t j) { return truth_observed == nullptr || truth_observed[f * J + j] != 0; };
  auto finite = [](const double* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); };
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t j = 0; j < J; ++j) {
      if (seen(f, j) && !finite(truth + (f * J + j) * 3))
        throw DataError("metrics: an observed ground-truth value is not finite");
    }
  }
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t j = 0; j < J; ++j) {
      if (seen(f, j) && !finite(recovered + (f * J + j) * 3)) {
        throw DataError("metrics: recovered value of joint '" + skeleton_.name(j) + "' in frame " + std::to_string(f) +
                        " is missing or not finite where the ground truth is observed");
      }
    }
  }
  // Positions with unobserved truth entries read as 0, as the definitions say.
  auto at = [&](const double* x, std::size_t f, std::size_t j, int a) {
    return seen(f, j) ? x[(f * J + j) * 3 + a] : 0.0;
  };
  auto scored = [&](std::size_t f, std::size_t j) { return seen(f, j) && kept[f * J + j] == 0; };
  auto length = [&](const double* x, std::size_t f, std::size_t p, std::size_t c) {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = at(x, f, c, a) - at(x, f, p, a);
      s += d * d;
    }
    return std::sqrt(s);
  };

  Sums clip;
  std::vector<Sums> per_joint(J);
  const auto& bones = skeleton_.bones();
  for (std::size_t f = 0; f < frames; ++f) {
    bool any = false;
    for (std::size_t j = 0; j < J; ++j) {
      if (!scored(f, j)) continue;
      double sq = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double d = at(truth, f, j, a) - at(recovered, f, j, a);
        sq += d * d;
      }
      clip.squared += sq;
      clip.distance += std::sqrt(sq);
      ++clip.entries;
      per_joint[j].squared += sq;
      per_joint[j].distance += std::sqrt(sq);
      ++per_joint[j].entries;
      any = true;
    }
    if (!any) continue;
    ++clip.frames;
    if (bones.empty()) continue;
    double truth_sum = 0.0, recovered_sum = 0.0;
    for (const auto& [pi, ci] : bones) {
      const auto p = static_cast<std::size_t>(pi), c = static_cast<std::size_t>(ci);
      if (!(seen(f, p) && seen(f, c))) continue;
      const double lt = length(truth, f, p, c), lr = length(recovered, f, p, c);
      truth_sum += lt;
      recovered_sum += lr;
      if (scored(f, p) || scored(f, c)) {
        clip.bone_error += std::abs(lt - lr);
        ++clip.bones;
        per_joint[c].bone_error += std::abs(lt - lr);
        ++per_joint[c].bones;
      }
    }
    clip.bone_sum_error += std::abs(truth_sum - recovered_sum);
  }
  if (!bones.empty()) clip.bone_frames = clip.frames;
  for (std::size_t k = 0; k < J; ++k) joints_[k].add(per_joint[k]);
  total_.add(clip);
  labels_[label].add(clip);
}

void MetricsAccumulator::add(const Motion& truth, const Motion& recovered, const Motion& damaged,
                             const std::string& label) {
  for (const Motion* m : {&recovered, &damaged}) {
    if (m->skeleton.names() != truth.skeleton.names()) {
      throw SkeletonError("'" + m->source + "' does not have the joints of '" + truth.source +
                          "' (same names, same order)");
    }
    if (m->frames() != truth.frames()) {
      throw DataError("'" + m->source + "' has " + std::to_string(m->frames()) + " frames, '" + truth.source +
                      "' has " + std::to_string(truth.frames()));
    }
  }
  if (truth.skeleton.names() != skeleton_.names()) {
    throw SkeletonError("'" + truth.source + "' does not have the joints this accumulator scores");
  }
  add(truth.frames(), truth.positions.data(), recovered.positions.data(), damaged.observed.data(),
      truth.observed.data(), label);
}

Scores MetricsAccumulator::total() const { return total_.scores(); }

std::map<std::string, Scores> MetricsAccumulator::by_label() const {
  std::map<std::string, Scores> out;
  for (const auto& [label, sums] : labels_) out[label] = sums.scores();
  return out;
}

std::vector<Scores> MetricsAccumulator::by_joint() const {
  std::vector<Scores> out;
  for (const Sums& s : joints_) out.push_back(s.scores());
  return out;
}

Scores score(const Motion& truth, const Motion& recovered, const Motion& damaged) {
  MetricsAccumulator acc(truth.skeleton);
  acc.add(truth, recovered, damaged);
  return acc.total();
}

}  // namespace ban
