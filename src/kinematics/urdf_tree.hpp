#pragma once
// Checks on the link/joint graph urdfdom built, before the chain is read from it. urdfdom
// links a child to every joint that names it and finds the root as the one link without a
// parent; it accepts self-loops, links with two parents and cycles away from the root, which
// would send any walk of the graph round for ever. Everything here iterates: a hostile file
// cannot drive the depth of a recursion.
#include <string>
#include <string_view>
#include <vector>

#include <urdf_model/model.h>

namespace vfix::urdf_detail {

/// Throws std::invalid_argument "<source>: <what>", escaped to one line.
[[noreturn]] void fail(const std::string& source, const std::string& what);

/// 's', for messages.
std::string in_quotes(std::string_view s);

/// "a, b, c", at most max_shown of them, then "... (N in all)".
std::string list_names(const std::vector<std::string>& names, std::size_t max_shown = 12);

/// Refuses every link and joint of the model whose name name_problem() refuses.
void check_names(const urdf::ModelInterface& model, const std::string& source);

/// Refuses a graph that is not a tree: a joint whose parent is its child, a link that is the
/// child of two joints, links not reachable from the root (they form a cycle: urdfdom has
/// made sure there is exactly one link without a parent). The message names the joints.
void check_tree(const urdf::ModelInterface& model, const std::string& source);

/// The leaf links below `base` (base excluded), depth first. The graph must be a tree.
std::vector<std::string> leaf_links(const urdf::Link& base);

}  // namespace vfix::urdf_detail
