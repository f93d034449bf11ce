# Writes a C++ source holding the viewer page template as a string:
#   cmake -DTEMPLATE=viewer/dist/template.html -DOUT=viewer_template.cpp -P vfix_viewer_embed.cmake
# Raw string literals of at most 16 000 bytes each (adjacent literals concatenate), so no
# escaping is needed and no compiler's literal limit is reached.
file(READ "${TEMPLATE}" page)
set(delim "vfix_page")
string(FIND "${page}" ")${delim}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${TEMPLATE} contains the raw-string delimiter )${delim}\"")
endif()
string(LENGTH "${page}" size)
set(body "")
set(chunk 16000)
foreach(at RANGE 0 ${size} ${chunk})
  string(SUBSTRING "${page}" ${at} ${chunk} piece)
  string(APPEND body "R\"${delim}(${piece})${delim}\"\n")
endforeach()
file(WRITE "${OUT}.tmp" "// Generated from ${TEMPLATE} by cmake/vfix_viewer_embed.cmake; do not edit.
#include \"template.hpp\"

namespace vfix::viewer_detail {
namespace {
constexpr char page[] =
${body};
}  // namespace
std::string_view page_template() noexcept { return {page, sizeof page - 1}; }
}  // namespace vfix::viewer_detail
")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
