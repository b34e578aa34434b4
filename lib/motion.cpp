#include "ban/motion.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <utility>

#include "ban/error.hpp"
#include "io/text.hpp"

namespace ban {

const char* to_string(Unit unit) noexcept {
  switch (unit) {
    case Unit::File:
      return "file";
    case Unit::Millimetre:
      return "mm";
    case Unit::Centimetre:
      return "cm";
    case Unit::Metre:
      return "m";
    case Unit::Inch:
      return "in";
  }
  return "file";
}

Unit parse_unit(std::string_view text) {
  std::string t = io::detail::lower(text);
  if (t == "mm" || t == "millimetre" || t == "millimeter") return Unit::Millimetre;
  if (t == "cm" || t == "centimetre" || t == "centimeter") return Unit::Centimetre;
  if (t == "m" || t == "metre" || t == "meter") return Unit::Metre;
  if (t == "in" || t == "inch" || t == "inches") return Unit::Inch;
  if (t == "file") return Unit::File;
  throw ArgumentError("unknown length unit '" + std::string(text) + "' (use mm, cm, m, in or file)");
}

namespace {
constexpr std::pair<UpAxis, const char*> kUpNames[] = {{UpAxis::PosX, "+x"}, {UpAxis::NegX, "-x"},
                                                       {UpAxis::PosY, "+y"}, {UpAxis::NegY, "-y"},
                                                       {UpAxis::PosZ, "+z"}, {UpAxis::NegZ, "-z"}};
}  // namespace

const char* to_string(UpAxis up) noexcept {
  for (const auto& [axis, name] : kUpNames)
    if (axis == up) return name;
  return "unknown";
}

UpAxis parse_up_axis(std::string_view text) {
  std::string t = io::detail::lower(text);
  if (t.size() == 1) t = "+" + t;
  for (const auto& [axis, name] : kUpNames)
    if (t == name) return axis;
  if (t == "unknown") return UpAxis::Unknown;
  throw ArgumentError("unknown up axis '" + std::string(text) + "' (use +x, -x, +y, -y, +z or -z)");
}

double metres_per(Unit unit) {
  switch (unit) {
    case Unit::Millimetre:
      return 0.001;
    case Unit::Centimetre:
      return 0.01;
    case Unit::Metre:
      return 1.0;
    case Unit::Inch:
      return 0.0254;
    case Unit::File:
      break;
  }
  throw ArgumentError("'file' units have no fixed size in metres");
}

Motion Motion::make(Skeleton skeleton, std::size_t frames, double fps, bool observed) {
  Motion m;
  const std::size_t j = skeleton.size();
  m.skeleton = std::move(skeleton);
  m.fps = fps;
  m.positions.assign(frames * j * 3, std::numeric_limits<double>::quiet_NaN());
  m.observed.assign(frames * j, observed ? 1 : 0);
  return m;
}

void Motion::validate() const {
  if (skeleton.empty()) throw DataError("motion has no joints", source);
  if (!(fps > 0.0) || !std::isfinite(fps)) throw DataError("motion fps must be positive", source);
  if (observed.size() % skeleton.size() != 0 || positions.size() != observed.size() * 3) {
    throw DataError("motion arrays do not match " + std::to_string(skeleton.size()) + " joints", source);
  }
  for (std::size_t i = 0; i < observed.size(); ++i) {
    if (!observed[i]) continue;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(positions[i * 3 + static_cast<std::size_t>(a)])) {
        throw DataError("observed value of joint '" + skeleton.name(i % skeleton.size()) + "' in frame " +
                            std::to_string(i / skeleton.size()) + " is not finite",
                        source);
      }
    }
  }
}

std::size_t Motion::observed_count() const {
  return static_cast<std::size_t>(std::count(observed.begin(), observed.end(), std::uint8_t{1}));
}

Motion convert_units(const Motion& motion, Unit unit) {
  if (unit == motion.unit) return motion;
  double from = 0.0;
  if (motion.unit == Unit::File) {
    if (!(motion.file_unit_metres > 0.0)) {
      throw ArgumentError(
          "cannot convert to " + std::string(to_string(unit)) + ": the size of this file's length unit is unknown",
          motion.source);
    }
    from = motion.file_unit_metres;
  } else {
    from = metres_per(motion.unit);
  }
  double to = 0.0;
  if (unit == Unit::File) {
    if (!(motion.file_unit_metres > 0.0)) throw ArgumentError("the file's length unit is unknown", motion.source);
    to = motion.file_unit_metres;
  } else {
    to = metres_per(unit);
  }
  Motion out = motion;
  const double s = from / to;
  for (double& v : out.positions) v *= s;
  out.unit = unit;
  return out;
}

Motion resample(const Motion& motion, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw ArgumentError("resample: fps must be positive");
  if (!(motion.fps > 0.0)) throw DataError("resample: source fps is not set", motion.source);
  if (fps == motion.fps) return motion;
  const std::size_t n = motion.frames();
  const std::size_t j = motion.joints();
  Motion out = motion;
  out.fps = fps;
  if (n == 0) return out;
  const double duration = static_cast<double>(n - 1) / motion.fps;
  const std::size_t m = static_cast<std::size_t>(std::floor(duration * fps + 1e-9)) + 1;
  out.positions.assign(m * j * 3, std::numeric_limits<double>::quiet_NaN());
  out.observed.assign(m * j, 0);
  for (std::size_t k = 0; k < m; ++k) {
    const double src = static_cast<double>(k) * motion.fps / fps;
    std::size_t i0 = static_cast<std::size_t>(std::floor(src));
    double w = src - static_cast<double>(i0);
    if (w < 1e-9) w = 0.0;
    if (w > 1.0 - 1e-9) {
      ++i0;
      w = 0.0;
    }
    if (i0 >= n) {
      i0 = n - 1;
      w = 0.0;
    }
    const std::size_t i1 = std::min(i0 + 1, n - 1);
    for (std::size_t jj = 0; jj < j; ++jj) {
      const bool o0 = motion.is_observed(i0, jj);
      const bool o1 = w == 0.0 ? true : motion.is_observed(i1, jj);
      if (!(o0 && o1)) continue;
      out.observed[k * j + jj] = 1;
      for (int a = 0; a < 3; ++a) {
        const double v0 = motion.at(i0, jj, a);
        out.positions[(k * j + jj) * 3 + static_cast<std::size_t>(a)] =
            w == 0.0 ? v0 : v0 + w * (motion.at(i1, jj, a) - v0);
      }
    }
  }
  return out;
}

Motion without_quantities(const Motion& motion, std::vector<std::size_t>* kept) {
  std::vector<std::size_t> keep;
  for (std::size_t j = 0; j < motion.joints(); ++j)
    if (std::find(motion.quantities.begin(), motion.quantities.end(), motion.skeleton.name(j)) ==
        motion.quantities.end())
      keep.push_back(j);
  if (kept) *kept = keep;
  if (keep.size() == motion.joints()) return motion;
  std::vector<std::string> names;
  for (std::size_t j : keep) names.push_back(motion.skeleton.name(j));
  Motion out = motion;
  out.skeleton = Skeleton(names, std::vector<int>(keep.size(), -1));
  out.quantities.clear();
  const std::size_t F = motion.frames(), J = motion.joints(), K = keep.size();
  out.positions.assign(F * K * 3, 0.0);
  out.observed.assign(F * K, 0);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t k = 0; k < K; ++k) {
      out.observed[f * K + k] = motion.observed[f * J + keep[k]];
      for (int a = 0; a < 3; ++a) out.at(f, k, a) = motion.at(f, keep[k], a);
    }
  return out;
}

}  // namespace ban
