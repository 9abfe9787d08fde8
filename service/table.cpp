#include "table.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace wbe::service {

TextTable::TextTable(std::vector<Column> columns) : columns_(std::move(columns)) {}

void TextTable::AddRow(std::vector<std::string> cells) {
  if (cells.size() != columns_.size()) {
    throw std::logic_error("TextTable::AddRow: expected " + std::to_string(columns_.size()) +
                           " cells, got " + std::to_string(cells.size()));
  }
  rows_.push_back(std::move(cells));
}

void TextTable::Print(std::ostream& out, const std::string& indent) const {
  std::vector<std::size_t> widths(columns_.size(), 0);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    widths[c] = columns_[c].header.size();
    for (const auto& row : rows_) {
      widths[c] = std::max(widths[c], row[c].size());
    }
  }
  const auto print_line = [&](const std::vector<std::string>& cells) {
    std::string line = indent;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c > 0) {
        line += "  ";
      }
      const std::string padding(widths[c] - cells[c].size(), ' ');
      line += columns_[c].align == Align::kRight ? padding + cells[c] : cells[c] + padding;
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out << line << '\n';
  };
  std::vector<std::string> headers;
  headers.reserve(columns_.size());
  for (const Column& column : columns_) {
    headers.push_back(column.header);
  }
  print_line(headers);
  for (const auto& row : rows_) {
    print_line(row);
  }
}

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text(buffer);
  if (!text.empty() && text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) {
    text.erase(0, 1);  // -0.000 prints as 0.000
  }
  return text;
}

std::string JoinFirst(const std::vector<std::string>& items, std::size_t max_items) {
  std::string text;
  const std::size_t shown = std::min(items.size(), max_items);
  for (std::size_t i = 0; i < shown; ++i) {
    if (i > 0) {
      text += ", ";
    }
    text += items[i];
  }
  if (items.size() > shown) {
    text += ", ... (+" + std::to_string(items.size() - shown) + " more)";
  }
  return text;
}

}  // namespace wbe::service
