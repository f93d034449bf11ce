#pragma once
// The page template, viewer/dist/template.html (or its fresh build), compiled in by
// cmake/vfix_viewer_embed.cmake (private to src/viewer).
#include <string_view>

namespace vfix::viewer_detail {
std::string_view page_template() noexcept;
}  // namespace vfix::viewer_detail
