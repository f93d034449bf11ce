// Models the project has never seen: seeded random URDF chains (random origins, axes of any
// length, joint types, branches off the chain, links above the base and below the tip, elements
// in shuffled order) written as XML, loaded, and compared with an independent FK computed from
// the generator's own parameters (plain 4×4 products, own rpy and Rodrigues formulas) and with
// finite-difference Jacobians.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "kin_helpers.hpp"
#include "support/seed.hpp"
#include "vfix/kinematics/urdf.hpp"

using namespace vfix;
using namespace vfix::kin_test;

namespace {

struct GenJoint {
  std::string name, type, parent, child;
  Vec3 xyz, rpy, axis;  // axis as written (any length)
  double lower = -1, upper = 1, velocity = 1;
};

struct GenModel {
  std::vector<std::string> links;
  std::vector<GenJoint> joints;
  std::vector<GenJoint> chain;  // base → tip
  std::string base, tip;        // as passed to the loader (may be empty)
  std::string base_name, tip_name;

  std::string xml(std::mt19937_64& rng) const {
    std::vector<std::string> elements;
    auto num = [](double v) {
      std::ostringstream os;
      os.imbue(std::locale::classic());
      os.precision(17);
      os << v;
      return os.str();
    };
    auto vec = [&](const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); };
    for (const auto& l : links) elements.push_back("  <link name=\"" + l + "\"/>\n");
    for (const auto& j : joints) {
      std::string e = "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n";
      e += "    <parent link=\"" + j.parent + "\"/>\n    <child link=\"" + j.child + "\"/>\n";
      e += "    <origin xyz=\"" + vec(j.xyz) + "\" rpy=\"" + vec(j.rpy) + "\"/>\n";
      if (j.type != "fixed" && j.type != "floating") e += "    <axis xyz=\"" + vec(j.axis) + "\"/>\n";
      if (j.type != "fixed")
        e += "    <limit lower=\"" + num(j.lower) + "\" upper=\"" + num(j.upper) + "\" velocity=\"" + num(j.velocity) +
             "\" effort=\"1\"/>\n";
      e += "  </joint>\n";
      elements.push_back(e);
    }
    std::shuffle(elements.begin(), elements.end(), rng);
    std::string out = "<?xml version=\"1.0\"?>\n<robot name=\"random\">\n";
    for (const auto& e : elements) out += e;
    return out + "</robot>\n";
  }
};

GenModel generate(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 1);
  GenModel g;
  int counter = 0;
  auto new_link = [&] {
    g.links.push_back("link_" + std::to_string(counter++) + "_" + std::to_string(rng() % 1000));
    return g.links.back();
  };
  auto new_joint = [&](const std::string& parent, const std::string& type) {
    GenJoint j;
    j.name = "joint_" + std::to_string(g.joints.size());
    j.type = type;
    j.parent = parent;
    j.child = new_link();
    j.xyz = 0.4 * Vec3(u(rng), u(rng), u(rng));
    j.rpy = M_PI * Vec3(u(rng), u(rng), u(rng));
    do {
      j.axis = Vec3(u(rng), u(rng), u(rng));
    } while (j.axis.norm() < 0.1);
    j.axis *= std::exp(1.5 * u(rng));  // lengths 0.2 … 4.5: the loader normalizes
    j.lower = -2.0 + u(rng);
    j.upper = j.lower + 0.5 + 2.0 * (1.0 + u(rng));
    j.velocity = 0.1 + 2.0 * (1.0 + u(rng));
    g.joints.push_back(j);
    return j;
  };
  const char* moving[] = {"revolute", "continuous", "prismatic", "fixed"};
  const char* any[] = {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"};
  auto pick = [&](const char* const* types, int n) { return std::string(types[rng() % static_cast<unsigned>(n)]); };

  const std::string root = new_link();
  std::string cur = root;
  const int above = static_cast<int>(rng() % 3);  // links above the base
  for (int i = 0; i < above; ++i) cur = new_joint(cur, pick(any, 6)).child;
  g.base_name = cur;
  g.base = (above == 0 && coin(rng)) ? "" : cur;
  const int length = 1 + static_cast<int>(rng() % 8);
  std::vector<std::string> chain_links{cur};
  for (int i = 0; i < length; ++i) {
    const GenJoint j = new_joint(cur, pick(moving, 4));
    g.chain.push_back(j);
    cur = j.child;
    chain_links.push_back(cur);
  }
  g.tip_name = cur;
  const int below = static_cast<int>(rng() % 3);  // the chain goes on below the tip
  std::string tail = cur;
  for (int i = 0; i < below; ++i) tail = new_joint(tail, pick(any, 6)).child;
  const int branches = static_cast<int>(rng() % 4);  // links hanging off the chain
  for (int i = 0; i < branches; ++i) new_joint(chain_links[rng() % chain_links.size()], pick(any, 6));
  g.tip = (below == 0 && branches == 0 && coin(rng)) ? "" : g.tip_name;
  return g;
}

/// The independent FK: poses of every chain link, base first.
std::vector<Eigen::Matrix4d> reference_fk(const GenModel& g, const VecX& q) {
  std::vector<Eigen::Matrix4d> poses{Eigen::Matrix4d::Identity()};
  int k = 0;
  for (const GenJoint& j : g.chain) {
    Eigen::Matrix4d t = poses.back() * homogeneous(rpy_matrix(j.rpy.x(), j.rpy.y(), j.rpy.z()), j.xyz);
    const Vec3 axis = j.axis / j.axis.norm();
    if (j.type == "revolute" || j.type == "continuous") {
      t = t * homogeneous(rodrigues(axis, q[k++]), Vec3::Zero());
    } else if (j.type == "prismatic") {
      t = t * homogeneous(Mat3::Identity(), axis * q[k++]);
    }
    poses.push_back(t);
  }
  return poses;
}

}  // namespace

TEST_CASE("random URDF chains: FK = independent 4x4 products, Jacobian = finite differences") {
  std::mt19937_64 rng(test::seed());
  const int models = test::count(300);
  const std::string file =
      (std::filesystem::temp_directory_path() / ("vfix_kin_random_" + std::to_string(::getpid()) + ".urdf")).string();
  double worst_fk = 0.0, worst_jac = 0.0;
  for (int m = 0; m < models; ++m) {
    const GenModel g = generate(rng);
    const std::string xml = g.xml(rng);
    INFO("model " << m << ":\n" << xml << "base '" << g.base << "', tip '" << g.tip << "'");
    RobotModel model = [&] {
      if (m % 4 != 0) return load_urdf_string(xml, g.tip, g.base, "random.urdf");
      std::ofstream(file) << xml;
      return load_urdf_file(file, g.tip, g.base);
    }();
    REQUIRE(model.base_link() == g.base_name);
    REQUIRE(model.tip_link() == g.tip_name);
    REQUIRE(model.chain().size() == g.chain.size());
    int k = 0;
    for (std::size_t i = 0; i < g.chain.size(); ++i) {
      const GenJoint& gj = g.chain[i];
      REQUIRE(model.chain()[i].name == gj.name);
      REQUIRE(std::string(to_string(model.chain()[i].type)) == gj.type);
      if (gj.type == "fixed") continue;
      REQUIRE(model.velocity_limits()[k] == gj.velocity);
      if (gj.type == "continuous") {
        REQUIRE(std::isinf(model.lower_limits()[k]));
        REQUIRE(std::isinf(model.upper_limits()[k]));
      } else {
        REQUIRE(model.lower_limits()[k] == gj.lower);
        REQUIRE(model.upper_limits()[k] == gj.upper);
      }
      ++k;
    }
    REQUIRE(model.dof() == k);

    KinematicsWorkspace ws(model);
    Matrix6X jac(6, model.dof());
    for (int c = 0; c < 4; ++c) {
      const VecX q = random_q(model, rng);
      forward_kinematics(model, ws, q);
      const std::vector<Eigen::Matrix4d> expected = reference_fk(g, q);
      for (std::size_t l = 0; l < expected.size(); ++l) {
        const double err = (ws.link_pose(static_cast<int>(l)).matrix() - expected[l]).cwiseAbs().maxCoeff();
        worst_fk = std::max(worst_fk, err);
        REQUIRE(err < 1e-12);
      }
      if (model.dof() == 0) continue;
      const int link = static_cast<int>(rng() % expected.size());
      const Vec3 point = random_point(rng, 0.3);
      point_jacobian(model, ws, link, point, jac);
      const double err = (jac - fd_jacobian(model, link, point, q)).cwiseAbs().maxCoeff();
      worst_jac = std::max(worst_jac, err);
      REQUIRE(err < 1e-7);
    }
  }
  std::filesystem::remove(file);
  WARN("random URDFs: " << models << " models, worst FK error " << worst_fk << ", worst |J - J_fd| " << worst_jac);
}
