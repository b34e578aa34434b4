// A motion clip as plain arrays: joint positions [frames][joints][3] and an observed mask
// [frames][joints]. Torch-free so that pipelines can use it without LibTorch headers; the
// torch-level view is in ban/motion_tensor.hpp.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ban/skeleton.hpp"

namespace ban {

// Length units positions can be expressed in. `File` means "whatever the file used" (for CMU
// ASF/AMC that is 1/0.45 inch); converting from File needs a known scale.
enum class Unit { File, Millimetre, Centimetre, Metre, Inch };

BAN_API const char* to_string(Unit unit) noexcept;
// Parses "mm", "cm", "m", "in"/"inch", "file" (case-insensitive); throws ArgumentError.
BAN_API Unit parse_unit(std::string_view text);
// Metres per one `unit` (File is not a physical unit: throws ArgumentError).
BAN_API double metres_per(Unit unit);

// The world axis that points up in a clip's coordinates. BVH and ASF/AMC are Y-up by their
// conventions; C3D states it (POINT:Y_SCREEN, the axis drawn upwards: "+Z" for most labs); CSV
// may say it in a '# up=+z' comment; TRC does not say. Unknown = not stated (ban/up_axis.hpp
// detects it where it matters).
enum class UpAxis { Unknown, PosX, NegX, PosY, NegY, PosZ, NegZ };

// "+x", "-x", "+y", "-y", "+z", "-z" or "unknown".
BAN_API const char* to_string(UpAxis up) noexcept;
// "+x"/"x"/"X"/"+X", "-x", ... and "unknown"; ArgumentError otherwise.
BAN_API UpAxis parse_up_axis(std::string_view text);

struct BAN_API Motion {
  Skeleton skeleton;
  double fps = 0.0;
  Unit unit = Unit::File;
  // Metres per file unit when unit == File and the scale is known, else 0.
  double file_unit_metres = 0.0;
  // frames * joints * 3 values; entries of unobserved joints are NaN.
  std::vector<double> positions;
  // frames * joints flags, 1 = observed.
  std::vector<std::uint8_t> observed;
  // Where the clip came from (a path), for error messages.
  std::string source;
  // The up axis as the file states it (or its format's convention); Unknown when not stated.
  UpAxis up = UpAxis::Unknown;
  // The number of frame 0 as the source numbered it, so that a written file lines up with its
  // source: an AMC's first frame number (1 for most CMU takes, 135 for some), a CSV's first
  // `frame` cell; 0 for formats without frame numbers (BVH) and for new clips. write_csv numbers
  // its rows first_frame, first_frame + 1, ... Copies (convert_units, resample, fillers) keep it;
  // after resampling it numbers frames at the new rate.
  int64_t first_frame = 0;
  // Joints (points) that hold other quantities than positions: a C3D's angles, forces, moments
  // and powers (POINT:ANGLES, ...; Vicon Nexus writes its model outputs as points). They are kept
  // as read, never filled and never used to fill another point (fill_with). Empty for other
  // files; names of this clip's joints.
  std::vector<std::string> quantities;

  std::size_t joints() const noexcept { return skeleton.size(); }
  std::size_t frames() const noexcept { return skeleton.empty() ? 0 : observed.size() / skeleton.size(); }
  double* pose(std::size_t frame) { return positions.data() + frame * joints() * 3; }
  const double* pose(std::size_t frame) const { return positions.data() + frame * joints() * 3; }
  double& at(std::size_t frame, std::size_t joint, int axis) {
    return positions[(frame * joints() + joint) * 3 + static_cast<std::size_t>(axis)];
  }
  double at(std::size_t frame, std::size_t joint, int axis) const {
    return positions[(frame * joints() + joint) * 3 + static_cast<std::size_t>(axis)];
  }
  bool is_observed(std::size_t frame, std::size_t joint) const { return observed[frame * joints() + joint] != 0; }

  // An all-observed (or all-missing) clip of `frames` frames with positions set to NaN.
  static Motion make(Skeleton skeleton, std::size_t frames, double fps, bool observed = true);

  // Throws DataError if the sizes disagree, fps is not positive, or an observed entry is not
  // finite.
  void validate() const;
  std::size_t observed_count() const;
};

// Converts the positions of `motion` to `unit` (scale only; the mask is unchanged).
BAN_API Motion convert_units(const Motion& motion, Unit unit);

// Resamples to `fps` by linear interpolation in time. A resampled sample is observed only if
// both neighbouring source frames are observed (a sample that falls exactly on a source frame
// takes that frame). Duration is kept: frame k is at time k / fps.
BAN_API Motion resample(const Motion& motion, double fps);

// The clip without its quantities' points (Motion::quantities: angles, forces, ... of a C3D),
// every other field as motion's, bones dropped (a C3D's points have none); `kept`, when given,
// gets the kept joints' indices in `motion`. The clip itself when it has no quantities.
BAN_API Motion without_quantities(const Motion& motion, std::vector<std::size_t>* kept = nullptr);

}  // namespace ban
