// The ASF forward kinematics on its own (lib/io/asf_kinematics.hpp), with known answers on a
// two-bone chain: rest pose, a 90 degree dof rotation, the root's channels in their ASF order,
// a bone axis frame C turning a dof rotation into one about another global axis.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "../lib/io/asf_kinematics.hpp"
#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"

namespace {

using ban::io::Asf;
using ban::io::detail::AsfKinematics;

// root -> upper (2 along +x, dof rz) -> lower (1 along +x, no dofs); `upper_axis` is the
// upper bone's "axis" line and `root_order` the root's channel order.
Asf chain(const std::string& upper_axis = "axis 0 0 0 XYZ\n    dof rz",
          const std::string& root_order = "TX TY TZ RX RY RZ") {
  std::istringstream in(
      ":version 1.10\n:name chain\n:units\n  length 1.0\n  angle deg\n:root\n  order " + root_order +
      "\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n"
      "  begin\n    id 1\n    name upper\n    direction 1 0 0\n    length 2\n    " +
      upper_axis +
      "\n  end\n"
      "  begin\n    id 2\n    name lower\n    direction 1 0 0\n    length 1\n    axis 0 0 0 XYZ\n  end\n"
      ":hierarchy\n  begin\n    root upper\n    upper lower\n  end\n");
  return ban::io::parse_asf(in, "chain.asf");
}

struct Frame {
  std::vector<double> values = std::vector<double>(3 * 6, 0.0);  // root, upper, lower
  double& root(std::size_t k) { return values[k]; }
  double& upper(std::size_t k) { return values[6 + k]; }
};

std::vector<double> pose(const Asf& asf, Frame f, double to_rad = M_PI / 180.0) {
  AsfKinematics fk(asf);
  std::vector<double> out(3 * asf.skeleton.size(), NAN);
  fk.pose(f.values.data(), to_rad, out.data());
  return out;
}

void require_joint(const std::vector<double>& p, std::size_t joint, double x, double y, double z) {
  INFO("joint " << joint << ": " << p[3 * joint] << " " << p[3 * joint + 1] << " " << p[3 * joint + 2]);
  REQUIRE(p[3 * joint] == Approx(x).margin(1e-12));
  REQUIRE(p[3 * joint + 1] == Approx(y).margin(1e-12));
  REQUIRE(p[3 * joint + 2] == Approx(z).margin(1e-12));
}

}  // namespace

TEST_CASE("ASF kinematics: the plan counts each joint's channels") {
  const Asf asf = chain();
  REQUIRE(asf.skeleton.names() == std::vector<std::string>{"root", "upper", "lower"});
  const AsfKinematics fk(asf);
  REQUIRE(fk.root_values() == 6);
  REQUIRE(fk.dofs(0) == 1);
  REQUIRE(fk.dofs(1) == 0);
  REQUIRE(AsfKinematics(chain("axis 0 0 0 XYZ\n    dof rz", "TX RZ")).root_values() == 2);
}

TEST_CASE("ASF kinematics: a two-bone chain at rest and with a 90 degree rotation") {
  const Asf asf = chain();
  Frame f;
  SECTION("rest pose: the bones along +x") {
    const auto p = pose(asf, f);
    require_joint(p, 0, 0, 0, 0);
    require_joint(p, 1, 2, 0, 0);
    require_joint(p, 2, 3, 0, 0);
  }
  SECTION("upper rz 90: both bones turn to +y (lower has no dofs: its parent's rotation)") {
    f.upper(0) = 90;
    const auto p = pose(asf, f);
    require_joint(p, 1, 0, 2, 0);
    require_joint(p, 2, 0, 3, 0);
    SECTION("the same in radians") {
      f.upper(0) = M_PI / 2;
      const auto r = pose(asf, f, 1.0);
      for (std::size_t j = 0; j < 3; ++j) require_joint(r, j, p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    }
  }
  SECTION("root translation and rz 90, then upper rz 90: 180 degrees in all") {
    f.root(0) = 1, f.root(1) = 2, f.root(2) = 3, f.root(5) = 90;
    auto p = pose(asf, f);
    require_joint(p, 0, 1, 2, 3);
    require_joint(p, 1, 1, 4, 3);
    require_joint(p, 2, 1, 5, 3);
    f.upper(0) = 90;
    p = pose(asf, f);
    require_joint(p, 1, -1, 2, 3);
    require_joint(p, 2, -2, 2, 3);
  }
}

TEST_CASE("ASF kinematics: root values follow the ASF's channel order") {
  const Asf asf = chain("axis 0 0 0 XYZ\n    dof rz", "RZ TY TX TZ RX RY");
  Frame f;
  f.root(0) = 90;  // rz
  f.root(1) = 5;   // ty
  const auto p = pose(asf, f);
  require_joint(p, 0, 0, 5, 0);
  require_joint(p, 1, 0, 7, 0);
  require_joint(p, 2, 0, 8, 0);
}

TEST_CASE("ASF kinematics: the bone's axis frame C turns a dof rotation (C M C^-1)") {
  // C = Rz(90) maps the local x axis to global y: rx 90 is a rotation about global y, taking
  // +x to -z.
  const Asf asf = chain("axis 0 0 90 XYZ\n    dof rx");
  Frame f;
  f.upper(0) = 90;
  const auto p = pose(asf, f);
  require_joint(p, 1, 0, 0, -2);
  require_joint(p, 2, 0, 0, -3);
}

TEST_CASE("ASF kinematics: a hand-built ASF with bad channels is an ArgumentError") {
  Asf asf = chain();
  SECTION("a translation dof") {
    asf.bones[0].dofs = {"tx"};
    REQUIRE_THROWS_AS(AsfKinematics(asf), ban::ArgumentError);
  }
  SECTION("more than 3 dofs") {
    asf.bones[0].dofs = {"rx", "ry", "rz", "rx"};
    REQUIRE_THROWS_AS(AsfKinematics(asf), ban::ArgumentError);
  }
  SECTION("a bad root channel") {
    asf.root_order = {"qx"};
    REQUIRE_THROWS_AS(AsfKinematics(asf), ban::ArgumentError);
  }
  SECTION("a bad axis order") {
    asf.bones[1].axis_order = "XXY";
    REQUIRE_THROWS_AS(AsfKinematics(asf), ban::ArgumentError);
  }
}
