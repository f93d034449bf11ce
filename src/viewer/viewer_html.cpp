#include <ostream>
#include <stdexcept>

#include "template.hpp"
#include "vfix/viewer/viewer.hpp"

namespace vfix {

void write_viewer_html(std::ostream& out, const ViewerData& data) {
  static constexpr std::string_view placeholder = "/*VFIX_DATA*/";
  const std::string_view page = viewer_detail::page_template();
  const std::size_t at = page.find(placeholder);
  if (at == std::string_view::npos) throw std::logic_error("viewer: the page template has no data placeholder");
  const std::string json = viewer_json(data);
  out << page.substr(0, at) << json << page.substr(at + placeholder.size());
  if (!out) throw std::runtime_error("viewer: error writing the page");
}

}  // namespace vfix
