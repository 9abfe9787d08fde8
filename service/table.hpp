#pragma once
/// Plain-text tables with aligned columns, for the CLI's human-readable output (setup code).

#include <ostream>
#include <string>
#include <vector>

namespace wbe::service {

class TextTable {
 public:
  enum class Align { kLeft, kRight };
  struct Column {
    std::string header;
    Align align = Align::kLeft;
  };

  explicit TextTable(std::vector<Column> columns);
  /// Adds one row; it must have as many cells as there are columns (throws std::logic_error).
  void AddRow(std::vector<std::string> cells);
  /// Writes the header and the rows, each line starting with `indent`; columns are separated by
  /// two spaces and trailing blanks are trimmed.
  void Print(std::ostream& out, const std::string& indent = "  ") const;

 private:
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

/// Fixed-point formatting, e.g. FormatFixed(0.78539, 4) == "0.7854".
std::string FormatFixed(double value, int decimals);

/// "a, b, c, ... (+N more)": at most `max_items` items of `items`, joined with ", ".
std::string JoinFirst(const std::vector<std::string>& items, std::size_t max_items);

}  // namespace wbe::service
