// Names and tree shape of a parsed URDF (see urdf_tree.hpp).
#include "urdf_tree.hpp"

#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "vfix/kinematics/names.hpp"

namespace vfix::urdf_detail {

void fail(const std::string& source, const std::string& what) {
  throw std::invalid_argument(escape_for_message(source + ": " + what));
}

std::string in_quotes(std::string_view s) {
  std::string out(1, '\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

std::string list_names(const std::vector<std::string>& names, std::size_t max_shown) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max_shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > max_shown) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

namespace {

void check_name(const std::string& source, std::string_view kind, const std::string& name) {
  const std::string_view problem = name_problem(name);
  if (!problem.empty())
    fail(source, std::string(kind) + " " + in_quotes(name) + ": the name " + std::string(problem) +
                     " (names must be printable UTF-8 text: they head CSV columns and JSON keys)");
}

/// child link → the joint that names it as its child, refusing self-loops and second parents.
std::unordered_map<std::string, const urdf::Joint*> parent_joints(const urdf::ModelInterface& model,
                                                                  const std::string& source) {
  std::unordered_map<std::string, const urdf::Joint*> parent_of;
  for (const auto& [name, joint] : model.joints_) {
    const std::string& child = joint->child_link_name;
    if (joint->parent_link_name == child)
      fail(source, "the URDF is not a tree: joint " + in_quotes(name) + " has link " + in_quotes(child) +
                       " as both its parent and its child");
    const auto [it, inserted] = parent_of.emplace(child, joint.get());
    if (!inserted)
      fail(source, "the URDF is not a tree: link " + in_quotes(child) + " is the child of two joints, " +
                       in_quotes(it->second->name) + " and " + in_quotes(name) + " (each link has one parent)");
  }
  return parent_of;
}

/// The links reachable from the root along child links.
std::unordered_set<std::string> reachable_from_root(const urdf::ModelInterface& model) {
  std::unordered_set<std::string> seen;
  std::vector<const urdf::Link*> stack{model.getRoot().get()};
  seen.insert(model.getRoot()->name);
  while (!stack.empty()) {
    const urdf::Link* link = stack.back();
    stack.pop_back();
    for (const auto& child : link->child_links)
      if (child && seen.insert(child->name).second) stack.push_back(child.get());
  }
  return seen;
}

}  // namespace

void check_names(const urdf::ModelInterface& model, const std::string& source) {
  for (const auto& [name, link] : model.links_) check_name(source, "link", name);
  for (const auto& [name, joint] : model.joints_) check_name(source, "joint", name);
}

void check_tree(const urdf::ModelInterface& model, const std::string& source) {
  const auto parent_of = parent_joints(model, source);
  const auto reached = reachable_from_root(model);
  for (const auto& [name, link] : model.links_) {
    if (reached.count(name)) continue;
    // Every link but the root has exactly one parent, and walking up from an unreachable link
    // never meets the root: the walk returns to a link it has seen, closing a cycle.
    std::vector<std::string> walked, joints;
    std::unordered_set<std::string> visited;
    std::string at = name;
    while (visited.insert(at).second) {
      const auto up = parent_of.find(at);
      if (up == parent_of.end()) fail(source, "the URDF is not a tree: link " + in_quotes(at) + " has no parent joint");
      walked.push_back(at);
      joints.push_back(up->second->name);
      at = up->second->parent_link_name;
    }
    std::size_t first = 0;  // the walk may enter the cycle from a link hanging below it
    while (walked[first] != at) ++first;
    joints.erase(joints.begin(), joints.begin() + static_cast<std::ptrdiff_t>(first));
    fail(source, "the URDF is not a tree: joints " + list_names(joints) + " form a cycle through link " +
                     in_quotes(at) + ", which the root link " + in_quotes(model.getRoot()->name) + " does not reach");
  }
}

std::vector<std::string> leaf_links(const urdf::Link& base) {
  std::vector<std::string> leaves;
  std::vector<const urdf::Link*> stack{&base};
  while (!stack.empty()) {
    const urdf::Link* link = stack.back();
    stack.pop_back();
    if (link->child_links.empty() && link != &base) leaves.push_back(link->name);
    for (auto it = link->child_links.rbegin(); it != link->child_links.rend(); ++it)
      if (*it) stack.push_back(it->get());
  }
  return leaves;
}

}  // namespace vfix::urdf_detail
