// What a fill did, gap by gap: the report `ban recover --report` writes and the mask of filled
// samples `--mask-out` writes. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ban/fill/gap_policy.hpp"
#include "ban/fill/method.hpp"

namespace ban {

struct BAN_API GapReportRow {
  std::string joint;            // the joint or marker
  std::size_t joint_index = 0;  // its index in the damaged clip
  std::size_t first = 0;        // first missing frame (0-based)
  std::size_t length = 0;       // frames
  double seconds = 0.0;         // length / fps
  bool filled = true;           // false: left missing, for `reason`
  OpenReason reason = OpenReason::Filled;
  std::string method;  // what filled it ("ensemble", "ban", "spline", "auto: rigid-body", ...; empty when open)
  // The ensemble's expected RMSE of this gap (the members' expected errors at this gap length,
  // from their probes and priors, weighted by their weights), in the clip's units; NaN for other
  // methods, for an open gap, or a joint of a mapped clip at no model point (MethodFill::rest_joints,
  // whose method is then MethodFill::rest_method).
  double expected_rmse = std::numeric_limits<double>::quiet_NaN();
  // Ensemble: each member's weight for this gap (they sum to 1), in member order; empty otherwise
  // (a static joint's gap, other methods, an open gap, a joint at no model point).
  std::vector<std::pair<std::string, double>> weights;
};

// The weights as the report files write them: "ban 0.21, lstm 0.30, ..." ("" when none).
BAN_API std::string weights_text(const GapReportRow& row);

// One row per gap of `damaged`, in find_gaps order. `outcomes` says which stayed filled (empty =
// every gap was filled); `fill` is what fill_with returned.
BAN_API std::vector<GapReportRow> gap_report(const Motion& damaged, const MethodFill& fill,
                                             const std::vector<GapOutcome>& outcomes = {});

// ArgumentError (naming `path`) unless its extension is .json or .csv (any case): call it before
// filling so that a bad path is refused before anything is written.
BAN_API void check_gap_report_path(const std::string& path);

// Writes the report as JSON (an object with the clip, the units and a "gaps" array) or CSV (one
// row per gap), by the extension of `path` (.json or .csv; ArgumentError otherwise); atomically.
BAN_API void write_gap_report(const std::vector<GapReportRow>& rows, const Motion& damaged, const std::string& path);

// Writes a CSV with a header `frame,<joint>,...` and one row per frame: 1 where `out` holds a
// sample that `damaged` lacks (filled), else 0; atomically. DataError when the shapes differ.
BAN_API void write_fill_mask(const Motion& damaged, const Motion& out, const std::string& path);

}  // namespace ban
