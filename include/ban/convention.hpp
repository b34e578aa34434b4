// Joint naming conventions, recognised without a joint map: which convention a clip's joints
// follow (CMU ASF, the CMU BVH conversions, Bandai Namco, LaFAN1, Mixamo, SMPL), and how its
// joints map onto a CMU-31 model, checked against the CMU skeleton's bone lengths. The
// conventions are data files (models/conventions/*.tsv, installed to share/ban/models/conventions),
// not code. Torch-free.
//
// Where a convention places a joint at a different point of the body (a BVH joint is the start of
// its bone, a CMU ASF joint the end), the file says which of its joints is at the point of which
// CMU-31 joint ('same'), and which is only the nearest it has ('near': model input only).
#pragma once

#include "ban/export.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ban/motion.hpp"

namespace ban {

struct BAN_API ConventionJoint {
  std::string joint;  // the convention's name
  std::string cmu31;  // the CMU-31 joint at that point
  bool same = true;   // false: 'near', the nearest point the convention has
};

struct BAN_API NamingConvention {
  std::string name;                       // e.g. "cmu-bvh"
  std::string description;                // one line, from the file
  std::string path;                       // the file it was read from
  std::vector<std::string> joints;        // its joints, in file order, each once
  std::vector<std::string> optional;      // joints a clip may lack (BVH End Sites): not counted for recognition
  std::vector<ConventionJoint> to_cmu31;  // its rows with a CMU-31 joint, in file order; the first row
                                          // whose joint a clip has gives that CMU-31 joint
};

// Reads a convention file (format in models/conventions/*.tsv). ParseError with file and line
// for a malformed row, an unknown 'same'/'near'/'optional', or a row given twice.
BAN_API NamingConvention read_convention(const std::string& path);
// Every shipped convention (models/conventions/*.tsv but the bone table), by name; read once.
// IoError when the folder is missing.
BAN_API const std::vector<NamingConvention>& shipped_conventions();
// The BVH End Sites ("<parent>_end") the shipped conventions name as optional joints, sorted;
// empty when no convention is installed. io::read_motion keeps these End Sites of a BVH file.
BAN_API std::vector<std::string> convention_end_sites();
// A joint name without a namespace prefix: "mixamorig:Hips" -> "Hips".
BAN_API std::string base_name(const std::string& joint);

// The first mirrored (left, right) joint pair, by `mirror` (ban::mirror_joints of `skeleton`),
// whose base name in lower case contains one of `keys`, the keys tried in order. The left one is
// the name that starts with 'l' or ends in "_l": "L_Shoulder" / "r_shoulder", "LSHO" / "RSHO",
// "LeftArm" / "RightArm", "Hand_L" / "Hand_R". Nothing when no pair matches.
BAN_API std::optional<std::pair<std::string, std::string>> mirrored_pair_named(const Skeleton& skeleton,
                                                                               const std::vector<std::size_t>& mirror,
                                                                               const std::vector<std::string>& keys);

struct BAN_API ConventionMatch {
  const NamingConvention* convention = nullptr;
  std::vector<std::string> found;    // convention joints the clip has
  std::vector<std::string> missing;  // convention joints the clip lacks
  std::vector<std::string> extra;    // clip joints (base names) the convention lacks
  // At least 90 % of the convention's joints are in the clip.
  bool recognised() const;
};

// The conventions ranked for `names` (prefixes ignored): most of the convention found first,
// then fewest extra joints. Empty when no convention is shipped.
BAN_API std::vector<ConventionMatch> rank_conventions(const std::vector<std::string>& names);
// "recognised as cmu-bvh (31 of 31 joints)", or "no known convention: closest lafan1, missing
// LeftToe, ...; not in it: ..." for messages.
BAN_API std::string describe(const ConventionMatch& match);

struct BAN_API BoneCheck {
  std::size_t checked = 0;               // CMU-31 bones with both ends at the 'same' point
  std::vector<std::string> disagreeing;  // bones (by end joint) off by more than 40 %
  double metres_per_unit = 0.0;          // the clip's scale against the CMU body
  bool passed() const;                   // >= 8 bones checked and >= 75 % of them agree
  std::string summary() const;
};

// How a clip's joints give a CMU-31 model's joints.
struct BAN_API ModelMap {
  const NamingConvention* convention = nullptr;
  std::string recognised;   // describe() of the convention match, e.g. "recognised as cmu-bvh (31 of 31 joints)"
  std::vector<int> source;  // per model joint: the clip joint at (or nearest) its point, -1 none
  std::vector<bool> same;   // per model joint: the source is at the same point (written back)
  BoneCheck bones;
  std::vector<std::string> unmapped;  // clip joints that give no model joint at the same point
};

// The map of a clip whose joint names are the model's in another order (each model joint from the
// clip joint of its name, all 'same', no bone check); nullopt unless the two name sets are equal.
BAN_API std::optional<ModelMap> map_by_names(const Skeleton& clip, const Skeleton& model);

// Maps `clip` onto `model`: by names (map_by_names) when the clip has the model's joints in another
// order, else (joints named as CMU-31) through the best recognised convention. nullopt
// with the reason in *why when no convention is recognised, a model joint has no source, or the
// bone check fails (the map would put joints at the wrong points of the body).
BAN_API std::optional<ModelMap> map_onto_model(const Motion& clip, const Skeleton& model, std::string* why = nullptr);
// The clip in the model's joint order and skeleton: each model joint takes its source's samples
// (observed where the source is). A clip in unknown units gets the bone check's scale.
BAN_API Motion to_model_order(const Motion& clip, const Skeleton& model, const ModelMap& map);
// `rest` (a fill of the whole clip) with the joints the map writes back taken from `filled`
// (a fill of to_model_order(clip)); observed samples of `clip` pass through.
BAN_API Motion from_model_order(const Motion& clip, const Motion& filled, const ModelMap& map, Motion rest);

}  // namespace ban
