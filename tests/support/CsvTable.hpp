#pragma once
// A CSV file with a header line, read whole, for tests that check what a program recorded
// (qrecoverd --record, qrecover-emu --truth, --trace, the recorder's files). Cells are kept as
// text; number() converts. Lines that start with '#' are comments (the recorder's header lines and
// gap notes), wherever they stand.
#include <cstddef>
#include <istream>
#include <string>
#include <vector>

namespace qrecover::testing {

class CsvTable {
 public:
  /// Reads `path`; empty (no header, no rows) if it cannot be read.
  static CsvTable read(const std::string& path);
  /// Reads the lines of `in` to its end.
  static CsvTable read(std::istream& in);
  /// Reads `text`, e.g. a header and a line a formatter made.
  static CsvTable fromText(const std::string& text);

  [[nodiscard]] const std::vector<std::string>& header() const { return header_; }
  /// The cells of row `row`, in the header's order.
  [[nodiscard]] const std::vector<std::string>& row(std::size_t row) const { return rows_.at(row); }

  /// Index of the column named `name`; throws std::out_of_range if there is none.
  [[nodiscard]] std::size_t column(const std::string& name) const;
  [[nodiscard]] std::size_t rows() const { return rows_.size(); }
  [[nodiscard]] const std::string& text(std::size_t row, std::size_t column) const {
    return rows_.at(row).at(column);
  }
  [[nodiscard]] double number(std::size_t row, std::size_t column) const;
  [[nodiscard]] long long integer(std::size_t row, std::size_t column) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace qrecover::testing
