#pragma once
// The fixture types of the scenario format, in ONE table: for each type its name, its keys,
// how its tolerance and parameters are read, its facet resolution and how the fixture is
// built. Adding a type is adding a row. Private to the compiled library.

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "vfix/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace vfix::detail {

struct FixtureTypeInfo {
  FixtureType type;
  std::string_view name;  ///< the scenario's spelling
  /// Facet resolution: 3 for [n, m] of a ball in R³, 2 for [n] of a disc, 0 when the
  /// constraint is linear already (no `facets` key).
  int facet_dim;
  bool angular;                        ///< ε in radians (else metres)
  double epsilon_max;                  ///< upper bound of ε (angular types) [rad]
  bool epsilon_max_open;               ///< ε < epsilon_max rather than ≤
  std::vector<std::string_view> keys;  ///< the type's own keys (shared ones aside)
  /// Reads the type's own keys into the spec.
  void (*parse)(const Reader& r, const MapView& m, FixtureSpec& f);
  /// Builds the fixture. @throws std::invalid_argument if it rejects its parameters.
  std::unique_ptr<Fixture> (*make)(const FixtureSpec& f);
};

/// Every type, in the order of FixtureType.
std::span<const FixtureTypeInfo> fixture_types();
const FixtureTypeInfo& fixture_type(FixtureType t);

}  // namespace vfix::detail
