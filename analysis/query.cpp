#include "analysis/query.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "analysis/json_writer.h"
#include "analysis/schema.h"
#include "des/error.h"

namespace cosearch::analysis {
namespace {

std::string real_full(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return fmt::format("{}", v);
}

std::string real_short(double v) {
  if (!std::isfinite(v)) return real_full(v);
  const double a = std::fabs(v);
  if (a != 0 && (a >= 1e9 || a < 1e-4)) return fmt::format("{:.6g}", v);
  // Fixed notation with at most 6 significant digits and no trailing zeros.
  const int int_digits = a == 0 ? 1 : static_cast<int>(std::floor(std::log10(a))) + 1;
  std::string s = fmt::format("{:.{}f}", v, std::max(0, 6 - int_digits));
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

std::string cell_text(const Value& v, bool table) {
  if (std::holds_alternative<std::monostate>(v)) return table ? "NULL" : "";
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) return table ? real_short(*d) : real_full(*d);
  return std::get<std::string>(v);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void write_json_value(JsonWriter& w, const Value& v) {
  if (std::holds_alternative<std::monostate>(v)) {
    w.null();
  } else if (const auto* i = std::get_if<std::int64_t>(&v)) {
    w.value(*i);
  } else if (const auto* d = std::get_if<double>(&v)) {
    w.value(*d);  // NaN and infinities become null
  } else {
    w.value(std::get<std::string>(v));
  }
}

bool is_number(const Value& v) {
  return std::holds_alternative<std::int64_t>(v) || std::holds_alternative<double>(v);
}

std::string format_table(const ResultTable& t) {
  const std::size_t n = t.columns.size();
  std::vector<std::size_t> width(n);
  std::vector<bool> numeric(n, true);
  std::vector<std::vector<std::string>> cells;
  cells.reserve(t.rows.size());
  for (std::size_t c = 0; c < n; ++c) width[c] = t.columns[c].size();
  for (const auto& row : t.rows) {
    std::vector<std::string> line;
    for (std::size_t c = 0; c < n; ++c) {
      line.push_back(cell_text(row[c], /*table=*/true));
      width[c] = std::max(width[c], line.back().size());
      if (!is_number(row[c]) && !std::holds_alternative<std::monostate>(row[c])) {
        numeric[c] = false;
      }
    }
    cells.push_back(std::move(line));
  }
  std::string out;
  auto emit = [&](const std::vector<std::string>& line) {
    std::string l;
    for (std::size_t c = 0; c < n; ++c) {
      if (c) l += "  ";
      l += numeric[c] ? fmt::format("{:>{}}", line[c], width[c])
                      : fmt::format("{:<{}}", line[c], width[c]);
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    out += l + "\n";
  };
  emit(t.columns);
  std::vector<std::string> rule;
  for (std::size_t c = 0; c < n; ++c) rule.emplace_back(width[c], '-');
  emit(rule);
  for (const auto& line : cells) emit(line);
  return out;
}

}  // namespace

ResultTable read_view(Store& store, std::string_view name, std::optional<std::int64_t> run_id,
                      std::size_t limit) {
  const auto& views = documented_views();
  const bool known =
      std::any_of(views.begin(), views.end(), [&](const ViewInfo& v) { return v.name == name; });
  if (!known) {
    std::string list;
    for (const ViewInfo& v : views) {
      if (!list.empty()) list += ", ";
      list += v.name;
    }
    throw InputError(store.path(), "view", std::string(name),
                     fmt::format("unknown view; the views are: {}", list));
  }
  // `name` is one of ours, so it is safe to splice into the SQL.
  std::string sql = fmt::format("SELECT * FROM {}", name);
  if (run_id) {
    const ResultTable shape = store.query(sql + " LIMIT 0");
    if (std::find(shape.columns.begin(), shape.columns.end(), "run_id") == shape.columns.end()) {
      throw InputError(store.path(), "run", std::to_string(*run_id),
                       fmt::format("view {} has no run_id column to filter on", name));
    }
    sql += fmt::format(" WHERE run_id = {}", *run_id);
  }
  if (limit) sql += fmt::format(" LIMIT {}", limit);
  return store.query(sql);
}

ResultTable read_query_file(Store& store, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "", "cannot read the query file");
  std::stringstream ss;
  ss << in.rdbuf();
  return store.query(ss.str());
}

std::string format_result(const ResultTable& table, OutputFormat format) {
  switch (format) {
    case OutputFormat::kTable:
      return format_table(table);
    case OutputFormat::kCsv: {
      std::string out;
      for (std::size_t c = 0; c < table.columns.size(); ++c) {
        if (c) out += ',';
        out += csv_field(table.columns[c]);
      }
      out += "\n";
      for (const auto& row : table.rows) {
        for (std::size_t c = 0; c < row.size(); ++c) {
          if (c) out += ',';
          out += csv_field(cell_text(row[c], /*table=*/false));
        }
        out += "\n";
      }
      return out;
    }
    case OutputFormat::kJson: {
      std::string out;
      for (const auto& row : table.rows) {
        JsonWriter w(out);
        w.begin_object();
        for (std::size_t c = 0; c < row.size(); ++c) {
          w.key(table.columns[c]);
          write_json_value(w, row[c]);
        }
        w.end_object();
        out += "\n";
      }
      return out;
    }
  }
  return {};
}

}  // namespace cosearch::analysis
