// The zip export: one CSV per sensor, header first (column order varies between app versions),
// read line by line with memchr and from_chars.
#include <algorithm>
#include <cstring>
#include <optional>
#include <set>

#include "api/sensorlogger.hpp"
#include "api/sensorlogger_records.hpp"
#include "api/zip_reader.hpp"
#include "base/ascii.hpp"

namespace traverse::api {
namespace {

using sensorlogger::Recording;
using sensorlogger::StreamInfo;
using sensorlogger::trim_field;

// Splits one line on commas; a field in double quotes may hold commas (its quotes are removed,
// "" inside is left as is: no numeric field needs it).
void split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t pos = 0;
  while (true) {
    if (pos < line.size() && line[pos] == '"') {
      const std::size_t close = line.find('"', pos + 1);
      if (close != std::string_view::npos) {
        fields.push_back(line.substr(pos + 1, close - pos - 1));
        const std::size_t comma = line.find(',', close);
        if (comma == std::string_view::npos) return;
        pos = comma + 1;
        continue;
      }
    }
    const std::size_t comma = line.find(',', pos);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(pos));
      return;
    }
    fields.push_back(line.substr(pos, comma - pos));
    pos = comma + 1;
  }
}

std::string base_name(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

std::string folder_of(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string_view::npos ? std::string() : std::string(path.substr(0, slash + 1));
}

bool ends_with_csv(std::string_view name) {
  return name.size() >= 4 && base::iequals(name.substr(name.size() - 4), ".csv");
}

// The lines of a text, without '\r', skipping blank ones; calls f(line, line_number, offset).
template <class F>
void for_each_line(std::string_view text, F&& f) {
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const void* nl = std::memchr(text.data() + pos, '\n', text.size() - pos);
    const std::size_t end =
        nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) : text.size();
    std::string_view line = text.substr(pos, end - pos);
    const std::size_t offset = pos;
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim_field(line).empty()) continue;
    if (!f(line, line_no, offset)) return;
  }
}

[[noreturn]] void fail(const std::string& file, std::size_t line, std::string field,
                       std::string detail, std::size_t offset) {
  ParseLocation where;
  where.line = line;
  where.record = file;
  where.field = std::move(field);
  where.byte_offset = offset;
  throw ParseError(std::move(where), std::move(detail));
}

std::string column_label(std::size_t index, std::string_view name) {
  return "column " + std::to_string(index + 1) + " (" + std::string(name) + ")";
}

std::string_view strip_bom(std::string_view text) {
  if (text.starts_with("\xef\xbb\xbf")) text.remove_prefix(3);
  return text;
}

// One line of a CSV as it is read, for the messages: its file, number, and where it starts.
struct CsvLine {
  const std::string& file;
  std::string_view text;
  std::size_t number, offset;
  const std::vector<std::string_view>& fields;

  std::size_t offset_of(std::size_t col) const {
    return offset + static_cast<std::size_t>(fields[col].data() - text.data());
  }
};

// Where a sensor file keeps its columns, from its header (the order varies between versions).
struct SensorColumns {
  std::vector<std::string> header;
  std::size_t time_col = 0;
  std::vector<std::ptrdiff_t> value_col;  // by the StreamInfo's column; -1 when absent
  std::size_t needed_fields = 0;          // a row must reach the last column used
};

SensorColumns find_columns(const CsvLine& line, const StreamInfo& info) {
  SensorColumns c;
  for (auto f : line.fields) c.header.emplace_back(trim_field(f));
  auto find = [&](std::string_view name) -> std::ptrdiff_t {
    for (std::size_t i = 0; i < c.header.size(); ++i)
      if (c.header[i] == name) return static_cast<std::ptrdiff_t>(i);
    return -1;
  };
  auto listed = [&] {
    std::string s;
    for (const auto& h : c.header) s += (s.empty() ? "" : ", ") + h;
    return s;
  };
  const std::ptrdiff_t t = find("time");
  if (t < 0)
    fail(line.file, line.number, "header",
         "expected a column named time (UTC epoch nanoseconds), found columns " + listed(),
         line.offset);
  c.time_col = static_cast<std::size_t>(t);
  c.needed_fields = c.time_col + 1;
  c.value_col.assign(info.columns.size(), -1);
  for (std::size_t k = 0; k < info.columns.size(); ++k) {
    c.value_col[k] = find(info.columns[k].name);
    if (c.value_col[k] < 0 && info.columns[k].required)
      fail(line.file, line.number, "header",
           "expected a column named " + std::string(info.columns[k].name) + ", found columns " +
               listed(),
           line.offset);
    c.needed_fields = std::max(c.needed_fields, static_cast<std::size_t>(c.value_col[k] + 1));
  }
  return c;
}

// One value of a row: NaN where the file has no such column, or leaves an optional one empty.
double read_value(const CsvLine& line, const SensorColumns& c, const sensorlogger::Column& column,
                  std::ptrdiff_t value_col) {
  if (value_col < 0) return engine::kNaN;
  const auto col = static_cast<std::size_t>(value_col);
  double v = 0;
  if (sensorlogger::parse_number(line.fields[col], v)) return v;
  // the app leaves a field empty when it has no value
  if (!column.required && trim_field(line.fields[col]).empty()) return engine::kNaN;
  fail(line.file, line.number, column_label(col, c.header[col]),
       trim_field(line.fields[col]).empty()
           ? std::string("expected a number, found an empty field")
           : "expected a number, found " + quote_excerpt(line.fields[col]),
       line.offset_of(col));
}

// One record: its time (returned) and its values in the StreamInfo's order, checked together.
std::int64_t read_record(const CsvLine& line, const SensorColumns& c, const StreamInfo& info,
                         double* values) {
  if (line.fields.size() < c.needed_fields)
    fail(line.file, line.number, {},
         "expected " + std::to_string(c.header.size()) +
             " comma-separated fields as in the header, found " +
             std::to_string(line.fields.size()),
         line.offset);
  std::int64_t t = 0;
  if (!sensorlogger::parse_time_ns(line.fields[c.time_col], t))
    fail(line.file, line.number, column_label(c.time_col, "time"),
         "expected an integer time in nanoseconds since 1970, found " +
             quote_excerpt(line.fields[c.time_col]),
         line.offset_of(c.time_col));
  const std::size_t width = info.columns.size();
  for (std::size_t k = 0; k < width; ++k)
    values[k] = read_value(line, c, info.columns[k], c.value_col[k]);
  std::size_t bad = 0;
  if (const std::string why = sensorlogger::check_record(info.stream, {values, width}, bad);
      !why.empty()) {
    const auto col = static_cast<std::size_t>(c.value_col[bad]);
    fail(line.file, line.number, column_label(col, c.header[col]),
         why + ", found " + quote_excerpt(trim_field(line.fields[col])), line.offset_of(col));
  }
  return t;
}

void read_sensor_csv(const std::string& file, std::string_view text, const StreamInfo& info,
                     Recording& rec) {
  text = strip_bom(text);
  auto& out = rec[info.stream];
  if (!out.time.empty())
    throw ParseError({}, "two files for one sensor: " + out.source + " and " + file);
  out.source = file;
  const std::size_t width = info.columns.size();
  std::vector<std::string_view> fields;
  std::optional<SensorColumns> columns;  // from the first line
  double values[8];
  // ~45 bytes a line for a 3-axis sensor
  out.time.reserve(text.size() / 45);
  out.values.reserve(text.size() / 45 * width);

  for_each_line(text, [&](std::string_view text_line, std::size_t line_no, std::size_t offset) {
    split(text_line, fields);
    const CsvLine line{file, text_line, line_no, offset, fields};
    if (!columns) {
      columns = find_columns(line, info);
      return true;
    }
    out.time.push_back(read_record(line, *columns, info, values));
    out.values.insert(out.values.end(), values, values + width);
    return true;
  });
  if (!columns) rec.notes.push_back(file + " is empty (no header): no samples");
}

void read_metadata_csv(const std::string& file, std::string_view text, Recording& rec) {
  std::vector<std::string_view> names, values;
  int row = 0;
  for_each_line(strip_bom(text), [&](std::string_view line, std::size_t, std::size_t) {
    split(line, row == 0 ? names : values);
    return ++row < 2;
  });
  if (row < 2) {
    rec.notes.push_back(file + " has no data row: platform unknown");
    return;
  }
  sensorlogger::apply_metadata(names, values, rec);
}

std::size_t count_rows(std::string_view text) {
  std::size_t lines = 0;
  for_each_line(text, [&](std::string_view, std::size_t, std::size_t) { return ++lines, true; });
  return lines > 0 ? lines - 1 : 0;
}

bool is_junk(std::string_view name) {
  return name.starts_with("__MACOSX/") || base_name(name) == ".DS_Store";
}

// The folder holding the recording: the one folder (or the root) with the sensor files.
std::string recording_folder(const std::vector<std::string>& names) {
  std::set<std::string> folders;
  for (const auto& n : names) {
    if (is_junk(n) || !ends_with_csv(n)) continue;
    const std::string file = base_name(n);
    const std::string stem = file.substr(0, file.size() - 4);
    if (sensorlogger::stream_for_file(stem) || base::iequals(stem, "metadata"))
      folders.insert(folder_of(n));
  }
  if (folders.size() > 1) {
    std::string list;
    for (const auto& f : folders)
      list += (list.empty() ? "\"" : ", \"") + (f.empty() ? "/" : f) + "\"";
    throw ParseError({}, "the export holds sensor files in more than one folder (" + list +
                             "): expected one recording, at the root or inside one folder");
  }
  return folders.empty() ? std::string() : *folders.begin();
}

// Reads the files of one recording; `contents(i)` gives file i's bytes on demand (a zip entry is
// inflated only when it is read), `unread(i)` what the note says of a file in the recording's
// folder that is not read ("(1742 rows)", "(276824 bytes)").
template <class Contents, class Unread>
ParsedSession parse_files(const std::vector<std::string>& names, Contents&& contents,
                          Unread&& unread, std::string_view format) {
  Recording rec;
  const std::string folder = recording_folder(names);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    if (name.empty() || name.back() == '/' || is_junk(name)) continue;
    const bool in_folder = folder_of(name) == folder;
    if (in_folder && ends_with_csv(name)) {
      const std::string file = base_name(name);
      const std::string stem = file.substr(0, file.size() - 4);
      if (const StreamInfo* info = sensorlogger::stream_for_file(stem)) {
        read_sensor_csv(name, contents(i), *info, rec);
        continue;
      }
      if (base::iequals(stem, "metadata")) {
        read_metadata_csv(name, contents(i), rec);
        continue;
      }
      rec.unused[name] = unread(i);
      continue;
    }
    rec.unused[name] = "";
  }
  return sensorlogger::assemble(std::move(rec), format);
}

}  // namespace

ParsedSession parse_sensorlogger_files(const std::vector<SensorLoggerFile>& files,
                                       std::string_view format) {
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(f.name);
  return parse_files(
      names, [&](std::size_t i) -> std::string_view { return files[i].contents; },
      [&](std::size_t i) { return "(" + std::to_string(count_rows(files[i].contents)) + " rows)"; },
      format);
}

ParsedSession parse_sensorlogger_zip(std::string_view bytes, const InflateBudget& budget) {
  const ZipReader zip(bytes, ZipReader::kMaxEntryBytes, budget);
  std::vector<std::string> names;
  for (const auto& e : zip.entries()) names.push_back(e.name);
  std::string current;  // the entry being read; only one is held at a time
  return parse_files(
      names,
      [&](std::size_t i) -> std::string_view {
        current = zip.read(zip.entries()[i]);
        return current;
      },
      // Not inflated: what the reconstruction does not read costs nothing but its name.
      [&](std::size_t i) {
        return "(" + std::to_string(zip.entries()[i].uncompressed_size) + " bytes)";
      },
      kSensorLoggerZipFormat);
}

}  // namespace traverse::api
