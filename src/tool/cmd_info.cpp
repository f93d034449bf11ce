// vfix info ROBOT.urdf [--base LINK] [--tip LINK] [--json]: the chain base → tip and its limits.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "commands.hpp"
#include "vfix/kinematics/urdf.hpp"

namespace vfix::tool {
namespace {

// JSON has no infinity: unbounded limits (continuous joints) are written as null.
nlohmann::json limit_json(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

std::string unit_of(JointType t, bool rate) {
  if (t == JointType::prismatic) return rate ? "m/s" : "m";
  return rate ? "rad/s" : "rad";
}

std::string fmt_limit(double v) {
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

const CommandSpec kInfoSpec{"info",
                            "ROBOT.urdf [--base LINK] [--tip LINK] [--json]",
                            "Prints the chain base -> tip: joints in order with type, axis, limits, velocity limits.",
                            {{"base", "LINK", "base link of the chain (default: the URDF root)"},
                             {"tip", "LINK", "tip link of the chain (default: the only leaf)"},
                             {"json", "", "print one JSON object instead of the table"}}};

}  // namespace

int cmd_info(const ArgList& argv) {
  const Args args(argv, kInfoSpec);
  if (args.help()) {
    kInfoSpec.print_help(stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one URDF file: vfix info " + kInfoSpec.synopsis);
  const std::string& path = args.positional().front();
  const RobotModel model = load_urdf_file(path, args.value("tip").value_or(""), args.value("base").value_or(""));

  if (args.flag("json")) {
    nlohmann::json joints = nlohmann::json::array();
    for (int k = 0; k < model.dof(); ++k) {
      const Joint& j = model.joint(k);
      joints.push_back({{"name", j.name},
                        {"type", std::string(to_string(j.type))},
                        {"lower", limit_json(j.lower)},
                        {"upper", limit_json(j.upper)},
                        {"velocity", j.velocity},
                        {"axis", {j.axis.x(), j.axis.y(), j.axis.z()}}});
    }
    nlohmann::json fixed = nlohmann::json::array();
    for (const Joint& j : model.chain())
      if (!j.moves()) fixed.push_back(j.name);
    const nlohmann::json out = {{"source", model.source()}, {"base", model.base_link()}, {"tip", model.tip_link()},
                                {"dof", model.dof()},       {"joints", joints},          {"fixed_joints", fixed},
                                {"links", model.links()}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf("%s: chain %s -> %s, %d DOF (%zu joints, %zu links)\n", model.source().c_str(), model.base_link().c_str(),
              model.tip_link().c_str(), model.dof(), model.chain().size(), model.links().size());
  std::printf("  %-3s %-16s %-11s %-26s %-12s %-12s %s\n", "#", "joint", "type", "axis (joint frame)", "lower", "upper",
              "velocity");
  for (int k = 0; k < model.dof(); ++k) {
    const Joint& j = model.joint(k);
    char axis[64];
    std::snprintf(axis, sizeof axis, "%+.4f %+.4f %+.4f", j.axis.x(), j.axis.y(), j.axis.z());
    const std::string u = unit_of(j.type, false);
    std::printf("  %-3d %-16s %-11s %-26s %-12s %-12s %s %s\n", k + 1, j.name.c_str(),
                std::string(to_string(j.type)).c_str(), axis, (fmt_limit(j.lower) + " " + u).c_str(),
                (fmt_limit(j.upper) + " " + u).c_str(), fmt_limit(j.velocity).c_str(), unit_of(j.type, true).c_str());
  }
  std::string fixed;
  for (const Joint& j : model.chain())
    if (!j.moves()) fixed += (fixed.empty() ? "" : ", ") + j.name;
  if (!fixed.empty()) std::printf("  fixed joints on the chain: %s\n", fixed.c_str());
  return 0;
}

}  // namespace vfix::tool
