// Building blocks of report.html: escaping, inline images, CSV columns and SVG
// line plots (the report is static HTML; plots are drawn here, not by a library).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace salientgs {

std::string Base64(const std::string& bytes);
std::string HtmlEscape(const std::string& s);
// <img> with the file's bytes inline (PNG or JPEG by extension).
std::string InlineImage(const std::string& path, const std::string& alt);

// The numeric columns of a CSV file with a header line; an empty or
// non-numeric cell is NaN. An absent file gives no columns.
using CsvColumns = std::map<std::string, std::vector<double>>;
CsvColumns ReadCsvColumns(const std::string& path);

struct PlotSeries {
  std::string label;
  std::vector<std::pair<double, double>> xy;  // points with a non-finite y are skipped
};
// (x, y) pairs of two columns (rows where either is NaN are left out).
PlotSeries CsvSeries(const CsvColumns& csv, const std::string& x, const std::string& y, const std::string& label);

// A line plot of one or more series with axis ranges and a legend; empty when
// no series has two points.
std::string LinePlotSvg(const std::string& title, const std::string& x_label, const std::vector<PlotSeries>& series);

// A script that sorts every <table class="sortable"> by the column clicked
// (cells with data-value by that number, others by their text).
std::string SortableTablesScript();

}  // namespace salientgs
