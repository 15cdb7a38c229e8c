// tricam — small helpers shared by the command-line tools: argument parsing, JSON writing, plots.
#pragma once

#include <functional>
#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>

namespace cv {
class Mat;
}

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

/** \brief What a tool prints for an exception: one line, without what libraries add for programmers. Removes
 * the function signature, source file and line that PCL's exceptions carry ("void pcl::F(...) in /src/x.cpp @ 12
 * : message" becomes "message"), a leading "[Name] " tag, and, for a cv::Exception, everything but its
 * description ("OpenCV(4.6.0) /build/...: error: (-2:Unspecified error) could not find a writer ... in function
 * 'imwrite_'" becomes "OpenCV: could not find a writer ..."). Line breaks become "; ". */
std::string errorMessage(const std::exception& e);

/** \brief A tool's main: silences the libraries' own logging (OpenCV's log, PCL's console), runs `body` and
 * returns its exit status. A UsageError prints "TOOL: message" and the usage text on stderr and returns 2; any
 * other exception prints the one line "TOOL: message" (errorMessage) and returns 1. */
int run(const char* tool, const char* usage, const std::function<int()>& body);

/** \brief Calls `parse(value)` for option `--name`; the std::invalid_argument a parser throws for a value it
 * does not know becomes a UsageError "--name: its message". */
template <class Parse>
auto parseOption(const std::string& name, const std::string& value, Parse parse) -> decltype(parse(value)) {
  try {
    return parse(value);
  } catch (const std::invalid_argument& e) {
    throw UsageError("--" + name + ": " + e.what());
  }
}

/** \brief Runs `check`, a library's validation of values the options set (e.g. tricam::validate of the
 * occlusion parameters); the std::invalid_argument it throws becomes a UsageError with the same message. */
template <class Check>
void validateOptions(Check check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

/// Throws a UsageError "unexpected argument 'ARG'" if the command line has a positional argument.
void noPositional(const Args& args);

/** \brief Creates `dir` and its parents if they do not exist (a tool's output directory). Throws
 * std::runtime_error naming the directory when that fails or when it is a file. */
void ensureDirectory(const std::string& dir);

/// Creates the directory an output file `path` goes into (ensureDirectory of its parent, if it has one).
void ensureParentDirectory(const std::string& path);

/** \brief Checks that the input file `path` exists and is a readable file, not a directory; throws
 * std::runtime_error "path: no such file", "path: a directory, not WHAT" or "path: cannot open it". */
void checkInputFile(const std::string& path, const std::string& what);

/** \brief Checks a PCD file before PCL reads its data: an input file (checkInputFile), a header with fields and
 * at least one point, and point data that the header's size can come from — PCL's reader allocates what the
 * header claims (a damaged binary_compressed header can ask for gigabytes) before it looks at the data.
 * Returns the header (fields, width, height; no data). Throws std::runtime_error "path: ..." naming what is
 * wrong. */
pcl::PCLPointCloud2 checkPcdFile(const std::string& path);

/** \brief cv::imread(path, flags) for a tool's input image. The decoders' own messages (libpng, libjpeg write
 * to stderr) are discarded; a file that is missing or cannot be decoded throws std::runtime_error
 * "path: ..." naming it. Call it from one thread only: stderr is redirected while it decodes. */
cv::Mat readImage(const std::string& path, int flags);

/** \brief Sends stderr (the descriptor) to /dev/null while it lives: for library calls whose C dependencies
 * print to stderr themselves (libpng, libjpeg) while the tool reports the failure in its own words. */
class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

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
