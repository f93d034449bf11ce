#pragma once
/// @file
/// Which joint and link names vfix accepts, and how names appear in error messages.
///
/// A name from a URDF reaches CSV headers, JSON, the viewer page and Python dictionaries. Any
/// printable UTF-8 text can be carried by all of them (commas, quotes, spaces, non-ASCII
/// letters and markup are quoted or escaped by each output); an empty name, a control
/// character (C0 incl. tab, CR and LF, DEL, C1) or bytes that are not UTF-8 cannot, and are
/// refused when the model is built.

#include <string>
#include <string_view>

namespace vfix {

/// Why `name` cannot be a joint or link name ("is empty", "holds a control character",
/// "is not valid UTF-8"), or an empty view when it is fine. Not real-time (setup only).
std::string_view name_problem(std::string_view name) noexcept;

/// `text` made one line of valid UTF-8 for an error message: LF, CR and tab as \n, \r, \t,
/// other control characters (C0, DEL, C1) and bytes that are not UTF-8 as \xNN per byte;
/// everything else, including backslashes, unchanged (so escaping twice changes nothing).
std::string escape_for_message(std::string_view text);

}  // namespace vfix
