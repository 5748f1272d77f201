#include "colmap_ext/exe/report_html.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

std::string Base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out.push_back(kTable[(v >> s) & 63]);
  }
  if (i < bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint8_t(bytes[i + 1]) << 8;
    out.push_back(kTable[(v >> 18) & 63]);
    out.push_back(kTable[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kTable[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string InlineImage(const std::string& path, const std::string& alt) {
  const std::string mime = EndsWith(ToLower(path), ".png") ? "image/png" : "image/jpeg";
  return "<img alt=\"" + HtmlEscape(alt) + "\" src=\"data:" + mime + ";base64," + Base64(ReadTextFile(path)) +
         "\">";
}

CsvColumns ReadCsvColumns(const std::string& path) {
  CsvColumns columns;
  if (!ExistsFile(path)) return columns;
  std::istringstream in(ReadTextFile(path));
  std::string line;
  if (!std::getline(in, line)) return columns;
  const std::vector<std::string> header = Split(Trim(line), ",");
  std::vector<std::vector<double>*> by_index;
  for (const auto& name : header) by_index.push_back(&columns[Trim(name)]);
  while (std::getline(in, line)) {
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = Split(Trim(line), ",");
    for (size_t i = 0; i < by_index.size(); ++i) {
      double v = std::numeric_limits<double>::quiet_NaN();
      if (i < cells.size() && !Trim(cells[i]).empty()) {
        try {
          v = std::stod(cells[i]);
        } catch (const std::exception&) {
        }
      }
      by_index[i]->push_back(v);
    }
  }
  return columns;
}

PlotSeries CsvSeries(const CsvColumns& csv, const std::string& x, const std::string& y, const std::string& label) {
  PlotSeries s;
  s.label = label;
  const auto xi = csv.find(x), yi = csv.find(y);
  if (xi == csv.end() || yi == csv.end()) return s;
  for (size_t i = 0; i < std::min(xi->second.size(), yi->second.size()); ++i) {
    if (std::isfinite(xi->second[i]) && std::isfinite(yi->second[i])) s.xy.emplace_back(xi->second[i], yi->second[i]);
  }
  return s;
}

namespace {
std::string FormatTick(double v) {
  std::ostringstream s;
  s << std::setprecision(3) << v;
  return s.str();
}
}  // namespace

std::string LinePlotSvg(const std::string& title, const std::string& x_label, const std::vector<PlotSeries>& series) {
  static const char* kColors[] = {"#36c", "#d33", "#393", "#f90", "#939", "#099"};
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  bool any = false;
  for (const auto& s : series) {
    if (s.xy.size() < 2) continue;
    any = true;
    for (const auto& [x, y] : s.xy) {
      x0 = std::min(x0, x), x1 = std::max(x1, x);
      y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (!any) return "";
  if (y1 - y0 < 1e-12 * std::max(1.0, std::abs(y1))) y0 -= 0.5, y1 += 0.5;
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  const double left = 60, right = 410, top = 24, bottom = 190;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (right - left); };
  auto py = [&](double y) { return bottom - (y - y0) / (y1 - y0) * (bottom - top); };
  std::ostringstream svg;
  svg << std::fixed << std::setprecision(1)
      << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"420\" height=\"240\">"
      << "<rect width=\"420\" height=\"240\" fill=\"#fff\" stroke=\"#ccc\"/>"
      << "<text x=\"" << left << "\" y=\"15\" font-size=\"12\" font-weight=\"bold\">" << HtmlEscape(title) << "</text>"
      << "<line x1=\"" << left << "\" y1=\"" << bottom << "\" x2=\"" << right << "\" y2=\"" << bottom
      << "\" stroke=\"#999\"/><line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\"" << bottom
      << "\" stroke=\"#999\"/>"
      << "<text x=\"" << left - 4 << "\" y=\"" << top + 4 << "\" font-size=\"10\" text-anchor=\"end\">"
      << FormatTick(y1) << "</text><text x=\"" << left - 4 << "\" y=\"" << bottom << "\" font-size=\"10\" "
      << "text-anchor=\"end\">" << FormatTick(y0) << "</text>"
      << "<text x=\"" << left << "\" y=\"" << bottom + 13 << "\" font-size=\"10\">" << FormatTick(x0) << "</text>"
      << "<text x=\"" << right << "\" y=\"" << bottom + 13 << "\" font-size=\"10\" text-anchor=\"end\">"
      << FormatTick(x1) << "</text><text x=\"" << (left + right) / 2 << "\" y=\"" << bottom + 13
      << "\" font-size=\"10\" text-anchor=\"middle\">" << HtmlEscape(x_label) << "</text>";
  double legend_x = left, legend_y = 212;
  for (size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    if (s.xy.size() < 2) continue;
    const char* color = kColors[i % (sizeof(kColors) / sizeof(kColors[0]))];
    svg << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.5\" points=\"";
    for (const auto& [x, y] : s.xy) svg << px(x) << "," << py(y) << " ";
    svg << "\"/>";
    if (series.size() > 1) {
      const double width = 20 + 5.5 * s.label.size();  // the label at about 5.5 px a character
      if (legend_x + width > 415 && legend_x > left) legend_x = left, legend_y += 13;
      svg << "<rect x=\"" << legend_x << "\" y=\"" << legend_y - 4 << "\" width=\"10\" height=\"3\" fill=\"" << color
          << "\"/><text x=\"" << legend_x + 13 << "\" y=\"" << legend_y << "\" font-size=\"10\">"
          << HtmlEscape(s.label) << "</text>";
      legend_x += width;
    }
  }
  svg << "</svg>";
  return svg.str();
}

std::string SortableTablesScript() {
  return "<script>document.querySelectorAll('table.sortable').forEach(function(table){"
         "table.querySelectorAll('thead th').forEach(function(th,col){th.style.cursor='pointer';"
         "th.addEventListener('click',function(){var body=table.tBodies[0],rows=Array.from(body.rows);"
         "var up=th.dataset.order!=='asc';th.dataset.order=up?'asc':'desc';"
         "var key=function(r){var c=r.cells[col];return c.dataset.value!==undefined?parseFloat(c.dataset.value)"
         ":c.textContent;};rows.sort(function(a,b){var x=key(a),y=key(b);var d=x<y?-1:x>y?1:0;return up?d:-d;});"
         "rows.forEach(function(r){body.appendChild(r);});});});});</script>";
}

}  // namespace salientgs
