#include "tests/support/CsvTable.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace qrecover::testing {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) {
    cells.push_back(cell);
  }
  return cells;
}

// The next line that is not a comment.
bool nextLine(std::istream& in, std::string& line) {
  while (std::getline(in, line)) {
    if (line.empty() || line.front() != '#') {
      return true;
    }
  }
  return false;
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path);
  return read(in);
}

CsvTable CsvTable::fromText(const std::string& text) {
  std::istringstream in(text);
  return read(in);
}

CsvTable CsvTable::read(std::istream& in) {
  CsvTable table;
  std::string line;
  if (!nextLine(in, line)) {
    return table;
  }
  table.header_ = split(line);
  while (nextLine(in, line)) {
    std::vector<std::string> cells = split(line);
    if (cells.size() == table.header_.size()) {  // a torn last line is not a row
      table.rows_.push_back(std::move(cells));
    }
  }
  return table;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) {
      return i;
    }
  }
  throw std::out_of_range("no column " + name);
}

double CsvTable::number(std::size_t row, std::size_t column) const {
  return std::stod(text(row, column));
}

long long CsvTable::integer(std::size_t row, std::size_t column) const {
  return std::stoll(text(row, column));
}

}  // namespace qrecover::testing
