#pragma once
/// @file
/// CSV as RFC 4180 writes it: fields separated by ',', records by '\n'; a field that holds a
/// comma, a double quote, CR or LF is written in double quotes with each inner quote doubled
/// (`el,bow` → `"el,bow"`, `a"b` → `"a""b"`); so is a field with leading or trailing blanks. Every CSV that vfix writes goes through
/// CsvWriter, every CSV it reads through CsvReader, so that names from a URDF (any XML
/// attribute value) reach every output intact. Not real-time: both allocate.

#include <cstdint>
#include <cstdio>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace vfix {

/// True if `field` must be quoted: it holds ',', '"', CR or LF, or starts or ends with a
/// space or tab (which the reader trims from unquoted fields).
bool csv_needs_quotes(std::string_view field) noexcept;
/// Appends `field` to `out`, quoted when it needs it.
void append_csv_field(std::string& out, std::string_view field);
/// Appends the shortest text that reads back as exactly `v` ("nan", "inf", "-inf" when not
/// finite).
void append_csv_number(std::string& out, double v);

/// A buffered CSV file: cells are appended left to right, end_row() closes the record.
class CsvWriter {
 public:
  /// Opens (truncates) `path`. @throws std::runtime_error "cannot write '<path>'".
  explicit CsvWriter(const std::string& path);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void text(std::string_view s);  ///< quoted when needed
  void number(double v);          ///< shortest round-trip form
  void integer(long long v);
  void empty();  ///< an empty cell
  void end_row();
  /// Flushes and closes. @throws std::runtime_error "error writing '<path>'".
  void close();
  const std::string& path() const noexcept { return path_; }

 private:
  void separate();
  void flush();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  bool row_start_ = true;
};

/// Reads CSV records from a stream. Quoted fields may hold commas, doubled quotes and line
/// breaks; unquoted fields are trimmed of spaces and tabs, a trailing CR is dropped (CRLF
/// files). Blank lines, and lines whose first non-blank character is '#', are skipped
/// between records.
class CsvReader {
 public:
  explicit CsvReader(std::istream& in) : in_(in) {}
  /// The next record into `fields`; false at the end of the input.
  /// @throws std::invalid_argument "line N: …" for a quote that is never closed or text
  ///         after a closing quote.
  bool next(std::vector<std::string>& fields);
  /// The line on which the last record read starts (from 1).
  int line() const noexcept { return record_line_; }

 private:
  bool next_line(std::string& line);
  std::istream& in_;
  int line_ = 0;
  int record_line_ = 0;
};

/// Splits one CSV record held in `text` (which may contain quoted line breaks).
/// @throws std::invalid_argument as CsvReader::next.
std::vector<std::string> split_csv_record(std::string_view text);

}  // namespace vfix
