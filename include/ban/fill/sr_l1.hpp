// SR-L1: l1-sparse representation of poses over a dictionary of poses, after Xiao et al. 2011
// ("Predicting missing markers in human motion capture using l1-sparse representation",
// Computer Animation and Virtual Worlds 22(2-3)). A damaged frame's observed coordinates are
// written as a sparse combination of dictionary poses restricted to those coordinates (plus a
// free translation); the missing coordinates are read from the same combination. Torch-free;
// see docs/baselines.md.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "ban/fill/gap_filler.hpp"

namespace ban {

// How the lasso codes are found.
enum class SrL1Solver {
  path,   // exactly, by the lasso's regularisation path (LARS with the lasso modification), double
  fista,  // FISTA (Beck & Teboulle 2009, single precision) for max_iterations, an approximation
};

struct BAN_API SrL1Options {
  // The l1 weight, relative to the smallest weight that gives the all-zero code
  // (||D_o^T y_o||_inf of the frame): the code minimises 1/2 ||D_o a - y_o||^2 + lambda ||a||_1.
  double lambda = 0.001;
  SrL1Solver solver = SrL1Solver::path;
  // fista only: iterations per frame, and the stop when no code changes by more than tolerance
  // (relative to its largest coefficient).
  std::size_t max_iterations = 200;
  double tolerance = 1e-4;
  // Refit the atoms the lasso selected by least squares (removes the l1 shrinkage bias; skipped
  // for a frame whose support is larger than its observed coordinates).
  bool debias = false;
  // Dictionaries larger than this are subsampled evenly (cost is linear in the atom count).
  std::size_t max_atoms = 256;
  // Threads that solve the frames' observed patterns in parallel (0 = one per core). The result
  // does not depend on it.
  std::size_t threads = 0;
  // With a training dictionary: scale the clip so its mean bone length (over frames where both
  // ends of a bone are observed) equals the dictionary's, fill, scale back. Makes the dictionary
  // work for any length unit and for people of another size. Off = the clip as it is.
  bool match_scale = false;
  // With a named training dictionary: turn every pose (dictionary and clip) about the vertical y
  // axis so the first of heading_pairs (right - left) observed in that frame points along +x, fill,
  // turn back. Frames with no pair observed take the heading of the nearest frame that has one.
  // The dictionary then spends no atoms on facing directions. Off = poses as they are.
  bool heading = false;
  std::vector<std::pair<std::string, std::string>> heading_pairs{{"lclavicle", "rclavicle"},
                                                                 {"lhipjoint", "rhipjoint"},
                                                                 {"LeftShoulder", "RightShoulder"},
                                                                 {"LeftUpLeg", "RightUpLeg"}};
};

class BAN_API SrL1Filler : public GapFiller {
 public:
  // No training dictionary: each clip's own complete frames (every joint observed that the
  // clip observes at all) are the dictionary.
  explicit SrL1Filler(SrL1Options options = {});
  // The fully observed frames of `training` (all on one skeleton; SkeletonError otherwise,
  // DataError when no frame is fully observed).
  explicit SrL1Filler(const std::vector<Motion>& training, SrL1Options options = {});
  // Poses as rows of a row-major (poses x 3 * joints) matrix, joint-major x, y, z. Throws
  // ArgumentError when the size is not a multiple of 3 * joints, or a value is not finite.
  SrL1Filler(const std::vector<double>& poses, std::size_t joints, SrL1Options options = {});

  std::string name() const override { return "sr-l1"; }
  // With a training dictionary, the clip's skeleton must have the dictionary's joint count
  // (and, for Motion training data, its joint names): SkeletonError otherwise. Frames with no
  // observed joint, and every frame when the clip has no complete frame to use as its own
  // dictionary, take LinearFiller's values.
  Motion fill(const Motion& damaged) const override;

  const SrL1Options& options() const noexcept { return options_; }
  // The training dictionary as a file, to ship it beside a model (JSON:
  // {"format":"ban-pose-dictionary","version":1,"unit":"cm","joints":[names],"poses":[[3J]...]},
  // root-relative poses in `unit`). save: ArgumentError without a training dictionary; written
  // atomically. load: IoError when unreadable, ParseError naming the file for malformed content.
  void save_dictionary(const std::string& path, const std::string& unit) const;
  static SrL1Filler load_dictionary(const std::string& path, SrL1Options options = {}, std::string* unit = nullptr);
  const std::vector<std::string>& joint_names() const noexcept { return joint_names_; }

  // Atoms in the training dictionary (0 without one).
  std::size_t atoms() const noexcept { return joints_ ? dictionary_.size() / (3 * joints_) : 0; }

 private:
  void set_dictionary(std::vector<double> poses, std::size_t joints);
  Motion fill_as_is(const Motion& damaged) const;
  Motion fill_turned(const Motion& damaged) const;
  void turn_dictionary();
  double dictionary_bone_length(const Skeleton& skeleton) const;

  SrL1Options options_;
  std::vector<double> dictionary_;  // root-relative poses, row-major atoms x 3J
  std::size_t joints_ = 0;
  std::vector<std::string> joint_names_;  // empty for a matrix dictionary
};

}  // namespace ban
