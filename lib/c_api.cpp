// The C API: every entry point catches everything and turns it into a status code + message.
#include "ban/ban.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/io/csv.hpp"
#include "ban/recover.hpp"
#include "ban/version.hpp"

struct ban_recoverer {
  ban::Recoverer recoverer;
  explicit ban_recoverer(const ban::RecoverOptions& options) : recoverer(options) {}
};

namespace {

thread_local std::string g_last_error;

ban_status status_of(ban::ErrorKind kind) {
  switch (kind) {
    case ban::ErrorKind::Parse:
      return BAN_ERROR_PARSE;
    case ban::ErrorKind::Skeleton:
      return BAN_ERROR_SKELETON;
    case ban::ErrorKind::Argument:
      return BAN_ERROR_ARGUMENT;
    case ban::ErrorKind::Io:
      return BAN_ERROR_IO;
    case ban::ErrorKind::Checkpoint:
      return BAN_ERROR_CHECKPOINT;
    case ban::ErrorKind::Limit:
      return BAN_ERROR_LIMIT;
    case ban::ErrorKind::Data:
      return BAN_ERROR_DATA;
    case ban::ErrorKind::Internal:
      return BAN_ERROR_INTERNAL;
  }
  return BAN_ERROR_UNKNOWN;
}

template <class F>
ban_status guarded(F&& f) noexcept {
  try {
    g_last_error.clear();
    f();
    return BAN_OK;
  } catch (const ban::Error& e) {
    g_last_error = e.what();
    return status_of(e.kind());
  } catch (const std::bad_alloc&) {
    g_last_error = "out of memory";
    return BAN_ERROR_UNKNOWN;
  } catch (const std::exception& e) {
    g_last_error = e.what();
    return BAN_ERROR_UNKNOWN;
  } catch (...) {
    g_last_error = "unknown error";
    return BAN_ERROR_UNKNOWN;
  }
}

void require(bool ok, const char* what) {
  if (!ok) throw ban::ArgumentError(what);
}

ban::Motion motion_from_arrays(size_t frames, size_t joints, const char* const* names, double fps,
                               const double* positions, const unsigned char* observed) {
  require(frames > 0 && joints > 0, "frames and joints must be positive");
  require(positions != nullptr && observed != nullptr, "positions and observed must not be NULL");
  require(frames <= (std::numeric_limits<size_t>::max() / 3) / joints, "frames x joints is too large");
  std::vector<std::string> n(joints), unnamed;
  std::vector<int> parents(joints, -1);
  for (size_t j = 0; j < joints; ++j) {
    n[j] = names && names[j] ? names[j] : "joint" + std::to_string(j);
  }
  ban::Motion m = ban::Motion::make(ban::Skeleton(n, parents), frames, fps, false);
  for (size_t i = 0; i < frames * joints; ++i) {
    m.observed[i] = observed[i] ? 1 : 0;
    for (int a = 0; a < 3; ++a) {
      m.positions[i * 3 + static_cast<size_t>(a)] =
          m.observed[i] ? positions[i * 3 + static_cast<size_t>(a)] : std::numeric_limits<double>::quiet_NaN();
    }
  }
  return m;
}

}  // namespace

extern "C" {

const char* ban_version(void) { return ban::version(); }
const char* ban_last_error(void) { return g_last_error.c_str(); }

const char* ban_status_name(ban_status status) {
  switch (status) {
    case BAN_OK:
      return "ok";
    case BAN_ERROR_PARSE:
      return "parse error";
    case BAN_ERROR_SKELETON:
      return "skeleton error";
    case BAN_ERROR_ARGUMENT:
      return "invalid argument";
    case BAN_ERROR_IO:
      return "i/o error";
    case BAN_ERROR_CHECKPOINT:
      return "checkpoint error";
    case BAN_ERROR_LIMIT:
      return "limit exceeded";
    case BAN_ERROR_DATA:
      return "data error";
    case BAN_ERROR_INTERNAL:
      return "internal error";
    case BAN_ERROR_UNKNOWN:
      break;
  }
  return "unknown error";
}

ban_status ban_recoverer_open(const char* model_path, ban_recoverer** out) {
  if (out) *out = nullptr;
  return guarded([&] {
    require(out != nullptr, "ban_recoverer_open: out must not be NULL");
    ban::RecoverOptions options;
    if (model_path) options.model_path = model_path;
    *out = new ban_recoverer(options);
  });
}

void ban_recoverer_close(ban_recoverer* recoverer) { delete recoverer; }

size_t ban_recoverer_joint_count(const ban_recoverer* r) { return r ? r->recoverer.joint_names().size() : 0; }

const char* ban_recoverer_joint_name(const ban_recoverer* r, size_t index) {
  if (!r || index >= r->recoverer.joint_names().size()) return nullptr;
  return r->recoverer.joint_names()[index].c_str();
}

double ban_recoverer_fps(const ban_recoverer* r) { return r ? r->recoverer.fps() : 0.0; }

ban_status ban_recover(ban_recoverer* r, size_t frames, size_t joints, const char* const* joint_names, double fps,
                       const double* positions, const unsigned char* observed, double* out_positions, size_t* filled) {
  return guarded([&] {
    require(r != nullptr, "ban_recover: recoverer must not be NULL");
    require(joint_names != nullptr, "ban_recover: joint_names must not be NULL");
    require(out_positions != nullptr, "ban_recover: out_positions must not be NULL");
    for (size_t j = 0; j < joints; ++j) require(joint_names[j] != nullptr, "ban_recover: a joint name is NULL");
    const ban::Motion damaged = motion_from_arrays(frames, joints, joint_names, fps, positions, observed);
    const ban::Recovery rec = r->recoverer.recover(damaged);
    std::memcpy(out_positions, rec.motion.positions.data(), rec.motion.positions.size() * sizeof(double));
    // Observed entries: the caller's own bits (also for -0.0 and the like).
    for (size_t i = 0; i < frames * joints; ++i)
      if (observed[i]) std::memcpy(out_positions + i * 3, positions + i * 3, 3 * sizeof(double));
    if (filled) *filled = rec.stats.filled;
  });
}

ban_status ban_recover_csv(ban_recoverer* r, const char* in_csv, const char* out_csv, double fps) {
  return guarded([&] {
    require(r != nullptr && in_csv != nullptr && out_csv != nullptr, "ban_recover_csv: NULL argument");
    ban::Motion damaged = ban::io::read_csv(in_csv);
    if (fps > 0) damaged.fps = fps;
    if (!(damaged.fps > 0)) throw ban::ArgumentError("no frame rate: pass fps or add a '# fps=' comment", in_csv);
    ban::io::write_csv(r->recoverer.fill(damaged), out_csv);
  });
}

ban_status ban_interpolate(const char* method, size_t frames, size_t joints, const double* positions,
                           const unsigned char* observed, double* out_positions) {
  return guarded([&] {
    require(method != nullptr && out_positions != nullptr, "ban_interpolate: NULL argument");
    const ban::Motion damaged = motion_from_arrays(frames, joints, nullptr, 1.0, positions, observed);
    ban::Motion filled;
    if (std::strcmp(method, "linear") == 0)
      filled = ban::LinearFiller().fill(damaged);
    else if (std::strcmp(method, "spline") == 0)
      filled = ban::SplineFiller().fill(damaged);
    else
      throw ban::ArgumentError(std::string("unknown method '") + method + "' (use linear or spline)");
    std::memcpy(out_positions, filled.positions.data(), filled.positions.size() * sizeof(double));
  });
}

}  // extern "C"
