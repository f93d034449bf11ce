#pragma once
// The section parsers of a scenario file, shared by scenario_parse.cpp (top level, robot,
// control, driver, phases) and phase_parse.cpp (a phase's fixtures and input). Private to
// the compiled library.

#include <string>
#include <vector>

#include "vfix/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace vfix::detail {

/// phases[i].fixtures[j]; the label stays empty when not given (assign_labels sets it).
FixtureSpec parse_fixture(const Reader& r, const YAML::Node& node, const std::string& path);
/// phases[i].input; `dir` resolves the path of a file input, `rate_hz` bounds the tremor
/// frequency and resamples timestamped files.
void parse_input(const Reader& r, const YAML::Node& node, const std::string& path, const std::string& dir,
                 double rate_hz, PhaseSpec& phase);
/// Labels: given ones must be unique in the phase; the others become the type name, or
/// <type>_<index> when the phase has several fixtures of that type.
void assign_labels(const Reader& r, PhaseSpec& phase, const std::vector<bool>& given);
/// A file named by `key` (as given in the scenario), resolved against `dir`; fails with both
/// paths when it is not a regular file.
/// Index of the moving joint `name` of `model`. @throws ScenarioError at `path` listing the
/// chain's moving joints when there is none of that name.
int moving_joint(const Reader& r, const RobotModel& model, const std::string& path, const std::string& name);

/// `frames:` (before the phases).
void parse_frames(const Reader& r, const YAML::Node& node, const std::string& dir, Scenario& s);
/// Every `frame:` of the phases names a frame of `frames:`.
void check_frame_names(const Reader& r, const Scenario& s);
std::string existing_file(const Reader& r, const std::string& key, const std::string& given, const std::string& dir);

}  // namespace vfix::detail
