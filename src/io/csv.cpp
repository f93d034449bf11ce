// RFC 4180 CSV: one writer and one reader for every CSV vfix writes or reads.
#include "vfix/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace vfix {
namespace {

/// Flush the write buffer beyond this many bytes.
constexpr std::size_t kFlushBytes = std::size_t{1} << 15;

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string trimmed(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && is_blank(s[b])) ++b;
  while (e > b && is_blank(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

/// Parses the fields of one record from `text`; `more(line)` reads the next line (without
/// its '\n') when a quoted field continues past the end, and returns false at the end.
template <class More>
void parse_record(std::string& text, More&& more, std::vector<std::string>& fields, int line) {
  fields.clear();
  std::size_t pos = 0;
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("line " + std::to_string(line) + ": " + what);
  };
  while (true) {
    std::size_t start = pos;
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
    if (pos < text.size() && text[pos] == '"') {
      std::string field;
      ++pos;
      while (true) {
        if (pos >= text.size()) {
          std::string next;
          if (!more(next)) fail("a quoted field is never closed");
          text += '\n';
          text += next;
          continue;
        }
        const char c = text[pos++];
        if (c != '"') {
          field += c;
        } else if (pos < text.size() && text[pos] == '"') {
          field += '"';
          ++pos;
        } else {
          break;
        }
      }
      while (pos < text.size() && is_blank(text[pos])) ++pos;
      if (pos < text.size() && text[pos] != ',') fail("text after the closing quote of a field");
      fields.push_back(std::move(field));
    } else {
      pos = start;
      const std::size_t comma = text.find(',', pos);
      const std::size_t end = comma == std::string::npos ? text.size() : comma;
      const std::string_view raw = std::string_view(text).substr(pos, end - pos);
      if (raw.find('"') != std::string_view::npos) fail("a double quote inside an unquoted field");
      fields.push_back(trimmed(raw));
      pos = end;
    }
    if (pos >= text.size()) return;
    ++pos;  // the comma
  }
}

}  // namespace

bool csv_needs_quotes(std::string_view field) noexcept {
  // Leading and trailing blanks too: CsvReader trims them from unquoted fields.
  const bool padded = !field.empty() && (is_blank(field.front()) || is_blank(field.back()));
  return padded || field.find_first_of(",\"\r\n") != std::string_view::npos;
}

void append_csv_field(std::string& out, std::string_view field) {
  if (!csv_needs_quotes(field)) {
    out.append(field);
    return;
  }
  out.push_back('"');
  for (const char c : field) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

void append_csv_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out.append(std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"));
    return;
  }
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  out.append(tmp, r.ptr);
}

CsvWriter::CsvWriter(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
  if (!file_) throw std::runtime_error("cannot write '" + path + "'");
  buffer_.reserve(2 * kFlushBytes);
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::separate() {
  if (!row_start_) buffer_.push_back(',');
  row_start_ = false;
}

void CsvWriter::text(std::string_view s) {
  separate();
  append_csv_field(buffer_, s);
}

void CsvWriter::number(double v) {
  separate();
  append_csv_number(buffer_, v);
}

void CsvWriter::integer(long long v) {
  separate();
  char tmp[24];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buffer_.append(tmp, r.ptr);
}

void CsvWriter::empty() { separate(); }

void CsvWriter::end_row() {
  buffer_.push_back('\n');
  row_start_ = true;
  if (buffer_.size() > kFlushBytes) flush();
}

void CsvWriter::flush() {
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    throw std::runtime_error("error writing '" + path_ + "'");
  buffer_.clear();
}

void CsvWriter::close() {
  if (!file_) return;
  flush();
  const bool failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed) throw std::runtime_error("error writing '" + path_ + "'");
}

bool CsvReader::next_line(std::string& line) {
  if (!std::getline(in_, line)) return false;
  ++line_;
  return true;
}

bool CsvReader::next(std::vector<std::string>& fields) {
  std::string text;
  while (true) {
    if (!next_line(text)) return false;
    const auto first = text.find_first_not_of(" \t\r");
    if (first != std::string::npos && text[first] != '#') break;
  }
  record_line_ = line_;
  parse_record(
      text, [this](std::string& more) { return next_line(more); }, fields, record_line_);
  return true;
}

std::vector<std::string> split_csv_record(std::string_view text) {
  std::string copy(text);
  std::vector<std::string> fields;
  parse_record(
      copy, [](std::string&) { return false; }, fields, 1);
  return fields;
}

}  // namespace vfix
