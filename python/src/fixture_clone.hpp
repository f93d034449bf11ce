#pragma once
// A CycleSolver owns its fixtures; the Python fixture objects stay usable (and shareable
// between solvers), so each solver gets its own copy.
#include <memory>

#include "vfix/fixtures/fixture.hpp"

namespace vfix::python {

/// A copy of one of the eight fixture classes. @throws std::invalid_argument for another type.
std::unique_ptr<Fixture> clone_fixture(const Fixture& f);

}  // namespace vfix::python
