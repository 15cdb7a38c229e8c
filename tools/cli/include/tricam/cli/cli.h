// tricam — small helpers shared by the command-line tools: argument parsing, JSON writing, plots.
#pragma once

#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tricam::cli {

/** \brief `--name value` / `--flag` parser. Unknown options and missing values are errors that name the option. */
class Args {
 public:
  /// `flags`: options without a value; `options`: options with one value (repeatable).
  Args(int argc, char** argv, const std::vector<std::string>& flags, const std::vector<std::string>& options);
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& def = "") const;
  std::vector<std::string> getAll(const std::string& name) const;
  double getDouble(const std::string& name, double def) const;
  int getInt(const std::string& name, int def) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::multimap<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

/// A usage error: the tool prints it with its usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief What a tool prints for an exception: its message without the ": " that exceptions built by PCL's
 * base class put before a message that carries no source location. */
std::string errorMessage(const std::exception& e);

/** \brief Creates `dir` and its parents if they do not exist (a tool's output directory). Throws
 * std::runtime_error naming the directory when that fails or when it is a file. */
void ensureDirectory(const std::string& dir);

/// Minimal streaming JSON writer (objects, arrays, numbers, strings, booleans).
class Json {
 public:
  explicit Json(std::ostream& os) : os_(os) {}
  Json& beginObject(const std::string& key = "");
  Json& endObject();
  Json& beginArray(const std::string& key = "");
  Json& endArray();
  Json& value(const std::string& key, double v);
  Json& value(const std::string& key, const std::string& v);
  Json& value(const std::string& key, const char* v) { return value(key, std::string(v)); }
  Json& value(const std::string& key, bool v);
  Json& value(const std::string& key, int v) { return value(key, static_cast<double>(v)); }
  Json& value(const std::string& key, std::size_t v) { return value(key, static_cast<double>(v)); }

 private:
  void prefix(const std::string& key);
  std::ostream& os_;
  std::vector<bool> first_{true};
};

/// One curve of a line plot.
struct Series {
  std::string label;
  std::vector<double> x, y;
  unsigned rgb = 0x1f77b4;
};

/// Writes a PNG line plot (OpenCV drawing, no X). Throws std::runtime_error naming the file on failure.
void writeLinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
                   const std::string& ylabel, const std::vector<Series>& series, double ymin = 0.0,
                   double ymax = 1.0);

}  // namespace tricam::cli
