// A marker set's structure from its data (ban/marker_tree.hpp), its local frame from the marker
// names (ban::marker_frame_joints), and training data over marker files whose subjects list the
// same markers in different orders (ban::load_clip_files).
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "ban/convention.hpp"
#include "ban/dataset.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/marker_tree.hpp"
#include "ban/preprocess.hpp"
#include "support/test_data.hpp"

namespace {

ban::Skeleton flat(std::vector<std::string> names) {
  const std::vector<int> parents(names.size(), -1);
  return ban::Skeleton(std::move(names), parents);
}

// Four markers: a and b on one rigid segment 10 apart, c swinging 5 to 15 from them (2 above a,
// 8 below b), d fixed 4 from c. Frames turn the whole set so that no coordinate is constant.
ban::Motion four_markers(std::size_t frames) {
  ban::Motion m = ban::Motion::make(flat({"a", "b", "c", "d"}), frames, 100.0);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = 0.1 * static_cast<double>(f), h = 0.3 * t;
    const double reach = 10.0 + 5.0 * std::sin(t);
    const double local[4][3] = {{0, 0, 0}, {0, 10, 0}, {reach, 2, 0}, {reach + 4, 2, 0}};
    for (std::size_t j = 0; j < 4; ++j) {
      m.at(f, j, 0) = local[j][0] * std::cos(h) - local[j][2] * std::sin(h);
      m.at(f, j, 1) = local[j][1];
      m.at(f, j, 2) = local[j][0] * std::sin(h) + local[j][2] * std::cos(h) + t;
    }
  }
  return m;
}

}  // namespace

TEST_CASE("distance spread: a known answer, and NaN without enough frames") {
  ban::Motion m = ban::Motion::make(flat({"a", "b"}), 4, 30.0);
  const double gaps[4] = {1, 3, 1, 3};  // mean 2, standard deviation 1 (unknown unit: metres)
  for (std::size_t f = 0; f < 4; ++f) {
    for (int a = 0; a < 3; ++a) m.at(f, 0, a) = m.at(f, 1, a) = 0.0;
    m.at(f, 1, 0) = gaps[f];
  }
  ban::MarkerTreeOptions o;
  o.min_frames = 4;
  CHECK(ban::distance_spread({&m}, 0, 1, o) == Approx(1.0));
  o.min_frames = 5;
  CHECK(std::isnan(ban::distance_spread({&m}, 0, 1, o)));
}

TEST_CASE("each marker's parent is the earlier marker its distance to varies least") {
  const ban::Motion m = four_markers(200);
  ban::MarkerTreeOptions loose;
  loose.max_spread = 100.0;
  const ban::Skeleton tree = ban::rigid_marker_tree({&m}, loose);
  CHECK(tree.names() == m.skeleton.names());
  // b is rigid with a; c's distance to b (8 to the side) varies less than to a; d is rigid with c.
  CHECK(tree.parents() == std::vector<int>{-1, 0, 1, 2});
  // By default c's distances vary too much (by metres) for a bone: c starts a tree of its own.
  CHECK(ban::rigid_marker_tree({&m}).parents() == std::vector<int>{-1, 0, -1, 2});
  CHECK(ban::distance_spread({&m}, 0, 1) == Approx(0.0).margin(1e-12));
  CHECK(ban::distance_spread({&m}, 2, 3) == Approx(0.0).margin(1e-12));
}

TEST_CASE("a marker never observed with an earlier one becomes a root; clips must share names") {
  ban::Motion m = four_markers(50);
  for (std::size_t f = 0; f < 50; ++f) m.observed[f * 4 + 3] = f < 25 ? 1 : 0;  // d only early
  for (std::size_t f = 0; f < 25; ++f) m.observed[f * 4 + 0] = m.observed[f * 4 + 1] = m.observed[f * 4 + 2] = 0;
  for (std::size_t f = 0; f < 50; ++f)
    if (!m.observed[f * 4 + 3]) m.at(f, 3, 0) = m.at(f, 3, 1) = m.at(f, 3, 2) = std::nan("");
  for (std::size_t f = 0; f < 25; ++f)
    for (std::size_t j = 0; j < 3; ++j) m.at(f, j, 0) = m.at(f, j, 1) = m.at(f, j, 2) = std::nan("");
  const ban::Skeleton tree = ban::rigid_marker_tree({&m});
  CHECK(tree.parent(3) == -1);
  ban::Motion other = four_markers(10);
  other.skeleton = flat({"a", "b", "c", "e"});
  other.source = "other.trc";
  try {
    ban::rigid_marker_tree({&m, &other});
    FAIL("no error");
  } catch (const ban::SkeletonError& e) {
    CHECK(e.file() == "other.trc");
  }
}

TEST_CASE("the local frame of a marker set comes from its side-named markers") {
  const auto oc = ban::marker_frame_joints(flat({"C7", "r.ASIS", "L.ASIS", "R_Shoulder", "L_Shoulder", "r_knee"}));
  REQUIRE(oc);
  CHECK(oc->root().empty());
  CHECK(oc->left_shoulder() == "L_Shoulder");
  CHECK(oc->right_shoulder() == "R_Shoulder");
  CHECK(oc->left_hip() == "L.ASIS");
  CHECK(oc->right_hip() == "r.ASIS");
  // CMU's 41 Vicon markers: LSHO/RSHO and the front waist markers.
  const auto cmu = ban::marker_frame_joints(flat({"RFWT", "LFWT", "RSHO", "LSHO", "STRN"}));
  REQUIRE(cmu);
  CHECK(cmu->left_shoulder() == "LSHO");
  CHECK(cmu->left_hip() == "LFWT");
  CHECK(cmu->right_hip() == "RFWT");
  // Hips alone give the heading too; no side pair at all gives none (and frame_joints_for says so).
  const auto hips = ban::marker_frame_joints(flat({"LASI", "RASI", "SACR"}));
  REQUIRE(hips);
  CHECK(hips->left_shoulder() == "LASI");
  CHECK_FALSE(ban::marker_frame_joints(flat({"m1", "m2", "m3"})));
  CHECK_THROWS_AS(ban::frame_joints_for(flat({"m1", "m2", "m3"})), ban::SkeletonError);
  CHECK(ban::frame_joints_for(flat({"LSHO", "RSHO", "LFWT", "RFWT"})).left_shoulder() == "LSHO");
}

TEST_CASE("map_by_names: the model's joints in another order, nothing else") {
  const ban::Skeleton model = flat({"a", "b", "c"});
  const auto map = ban::map_by_names(flat({"c", "a", "b"}), model);
  REQUIRE(map);
  CHECK(map->source == std::vector<int>{1, 2, 0});
  CHECK(map->same == std::vector<bool>{true, true, true});
  CHECK_FALSE(ban::map_by_names(flat({"c", "a", "x"}), model));
  CHECK_FALSE(ban::map_by_names(flat({"c", "a"}), model));
}

TEST_CASE("OpenCap walking trials of two subjects (markers in two orders) load as one marker set") {
  const std::string root = ban::test::data_dir() + "/markers/opencap51/";
  const std::string a = root + "subjA_AddBio_Expert1/walking1.trc", b = root + "subjB_nimble_Subject4/walking1.trc";
  const ban::Motion ra = ban::io::read_motion(a), rb = ban::io::read_motion(b);
  REQUIRE(ra.skeleton.names() != rb.skeleton.names());  // what the test is about
  const auto clips = ban::load_clip_files({a, b}, ban::DatasetOptions().fps(50).unit(ban::Unit::Centimetre));
  REQUIRE(clips.size() == 2);
  const ban::Skeleton& s = clips[0].motion.skeleton;
  CHECK(s.names() == ra.skeleton.names());
  CHECK(clips[1].motion.skeleton == s);
  // Every bone is steady (at most 15 mm spread) over the two clips; few markers start a tree.
  std::vector<ban::Motion> both;
  for (const auto& c : clips) both.push_back(c.motion);
  for (const auto& [p, c] : s.bones()) CHECK(ban::distance_spread({&both[0], &both[1]}, p, c) <= 0.015);
  CHECK(s.bones().size() + 8 >= s.size());
  // B's samples moved with their names: C7 of clip 1 is C7 of the file (cm, 100 -> 50 fps: frame 2
  // of the file is frame 1 of the clip).
  const std::size_t c7 = *s.find("C7"), c7_file = *rb.skeleton.find("C7");
  const double scale = rb.unit == ban::Unit::Metre ? 100.0 : rb.unit == ban::Unit::Millimetre ? 0.1 : 1.0;
  CHECK(clips[1].motion.at(1, c7, 1) == Approx(rb.at(2, c7_file, 1) * scale).epsilon(1e-9));
  // In walking no bone joins the two legs (OpenCap names them r_... and L_...).
  for (const auto& [p, c] : s.bones()) {
    const std::string a = s.name(p).substr(0, 2), b = s.name(c).substr(0, 2);
    CHECK_FALSE(((a == "r_" && b == "L_") || (a == "L_" && b == "r_")));
  }
  // A structure with other markers is refused, naming the file.
  const ban::Skeleton wrong({"x", "y"}, {-1, 0});
  CHECK_THROWS_AS(ban::load_clip_files({a}, ban::DatasetOptions().structure(wrong)), ban::SkeletonError);
}
