#include <tricam/cli/cli.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <system_error>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

namespace tricam::cli {

Args::Args(int argc, char** argv, const std::vector<std::string>& flags, const std::vector<std::string>& options) {
  auto in = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || a == "--") {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    const auto eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (in(flags, name)) {
      if (inline_value) throw UsageError("--" + name + " takes no value");
      values_.emplace(name, "");
    } else if (in(options, name)) {
      if (!inline_value) {
        if (i + 1 >= argc) throw UsageError("--" + name + " needs a value");
        value = argv[++i];
      }
      values_.emplace(name, value);
    } else {
      throw UsageError("unknown option --" + name);
    }
  }
}

std::string Args::get(const std::string& name, const std::string& def) const {
  auto it = values_.find(name);
  return it == values_.end() ? def : it->second;
}

std::vector<std::string> Args::getAll(const std::string& name) const {
  std::vector<std::string> out;
  auto range = values_.equal_range(name);
  for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
  return out;
}

double Args::getDouble(const std::string& name, double def) const {
  if (!has(name)) return def;
  const std::string s = get(name);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) throw UsageError("--" + name + ": expected a number, got '" + s + "'");
  return v;
}

int Args::getInt(const std::string& name, int def) const {
  if (!has(name)) return def;
  const std::string s = get(name);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0') throw UsageError("--" + name + ": expected an integer, got '" + s + "'");
  if (errno == ERANGE || v < INT_MIN || v > INT_MAX)
    throw UsageError("--" + name + ": " + s + " is out of range");
  return static_cast<int>(v);
}

void Json::prefix(const std::string& key) {
  if (!first_.back()) os_ << ",";
  first_.back() = false;
  if (!key.empty()) os_ << "\"" << key << "\":";
}

Json& Json::beginObject(const std::string& key) {
  prefix(key);
  os_ << "{";
  first_.push_back(true);
  return *this;
}
Json& Json::endObject() {
  first_.pop_back();
  os_ << "}";
  return *this;
}
Json& Json::beginArray(const std::string& key) {
  prefix(key);
  os_ << "[";
  first_.push_back(true);
  return *this;
}
Json& Json::endArray() {
  first_.pop_back();
  os_ << "]";
  return *this;
}
Json& Json::value(const std::string& key, double v) {
  prefix(key);
  if (std::isfinite(v)) {
    std::ostringstream s;
    s << std::setprecision(10) << v;
    os_ << s.str();
  } else {
    os_ << "null";
  }
  return *this;
}
Json& Json::value(const std::string& key, const std::string& v) {
  prefix(key);
  os_ << "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') os_ << '\\' << c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      os_ << buf;
    } else os_ << c;
  }
  os_ << "\"";
  return *this;
}
Json& Json::value(const std::string& key, bool v) {
  prefix(key);
  os_ << (v ? "true" : "false");
  return *this;
}

void writeLinePlot(const std::string& path, const std::string& title, const std::string& xlabel,
                   const std::string& ylabel, const std::vector<Series>& series, double ymin, double ymax) {
  const int W = 800, H = 520, L = 80, R = 200, T = 50, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double xmin = 1e300, xmax = -1e300;
  for (const auto& s : series)
    for (double x : s.x) {
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
  if (!(xmax > xmin)) {
    xmin = 0;
    xmax = 1;
  }
  auto px = [&](double x) { return L + (x - xmin) / (xmax - xmin) * (W - L - R); };
  auto py = [&](double y) { return H - B - (y - ymin) / (ymax - ymin) * (H - T - B); };
  const cv::Scalar black(0, 0, 0), grey(210, 210, 210);
  for (int k = 0; k <= 10; ++k) {
    const double y = ymin + (ymax - ymin) * k / 10.0, x = xmin + (xmax - xmin) * k / 10.0;
    cv::line(img, cv::Point(L, int(py(y))), cv::Point(W - R, int(py(y))), grey, 1);
    cv::line(img, cv::Point(int(px(x)), T), cv::Point(int(px(x)), H - B), grey, 1);
    std::ostringstream a, b;
    a << std::setprecision(2) << y;
    b << std::setprecision(2) << x;
    cv::putText(img, a.str(), cv::Point(L - 45, int(py(y)) + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    cv::putText(img, b.str(), cv::Point(int(px(x)) - 10, H - B + 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(L, T), cv::Point(W - R, H - B), black, 1);
  cv::putText(img, title, cv::Point(L, T - 18), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, xlabel, cv::Point((L + W - R) / 2 - 20, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1,
              cv::LINE_AA);
  cv::putText(img, ylabel, cv::Point(10, T - 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  int ly = T + 10;
  for (const auto& s : series) {
    const cv::Scalar col(s.rgb & 0xff, (s.rgb >> 8) & 0xff, (s.rgb >> 16) & 0xff);
    for (std::size_t i = 0; i + 1 < s.x.size(); ++i)
      cv::line(img, cv::Point(int(px(s.x[i])), int(py(s.y[i]))), cv::Point(int(px(s.x[i + 1])), int(py(s.y[i + 1]))),
               col, 2, cv::LINE_AA);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      cv::circle(img, cv::Point(int(px(s.x[i])), int(py(s.y[i]))), 3, col, cv::FILLED, cv::LINE_AA);
    cv::line(img, cv::Point(W - R + 12, ly), cv::Point(W - R + 40, ly), col, 3);
    cv::putText(img, s.label, cv::Point(W - R + 46, ly + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    ly += 22;
  }
  ensureParentDirectory(path);
  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception&) {  // no encoder for the extension
    written = false;
  }
  if (!written) throw std::runtime_error(path + ": cannot write the plot (a PNG file name in a writable directory?)");
}

std::string errorMessage(const std::exception& e) {
  std::string m;
  if (const auto* cv_error = dynamic_cast<const cv::Exception*>(&e)) {
    m = "OpenCV: " + cv_error->err;
  } else {
    m = e.what();
    // PCL's exceptions: "[FUNCTION ][in FILE ][@ LINE ]: message"; the function's signature may hold spaces.
    static const std::regex located(R"(^.*?(^| )in \S+ (@ [0-9]+ )?: )");
    std::smatch match;
    if (std::regex_search(m, match, located)) m = match.suffix();
    else if (m.rfind(": ", 0) == 0) m.erase(0, 2);
  }
  // A leading tag such as "[TricamGrabber] " or "[pcl::PCDReader::read] ".
  if (!m.empty() && m[0] == '[') {
    const std::size_t close = m.find("] ");
    if (close != std::string::npos && m.find(' ') > close) m.erase(0, close + 2);
  }
  while (!m.empty() && (m.back() == '\n' || m.back() == '\r' || m.back() == ' ')) m.pop_back();
  for (std::size_t i = 0; (i = m.find('\n', i)) != std::string::npos;) m.replace(i, 1, "; ");
  if (m.empty()) m = "unexpected error";
  return m;
}

int run(const char* tool, const char* usage, const std::function<int()>& body) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << tool << ": " << errorMessage(e) << "\n" << usage;
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << errorMessage(e) << "\n";
    return 1;
  } catch (...) {
    std::cerr << tool << ": unexpected error (not a std::exception)\n";
    return 1;
  }
}

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || std::filesystem::is_directory(dir, ec)) return;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(dir + ": cannot create the output directory");
}

void ensureParentDirectory(const std::string& path) {
  ensureDirectory(std::filesystem::path(path).parent_path().string());
}

void checkInputFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw std::runtime_error(path + ": no such file");
  if (std::filesystem::is_directory(status)) throw std::runtime_error(path + ": a directory, not " + what);
  if (!std::ifstream(path)) throw std::runtime_error(path + ": cannot open it");
}

namespace {

/// The point data a PCD header claims (POINTS, or WIDTH × HEIGHT, times the bytes of a point), from its text;
/// 0 when the header does not say. PCL's header reader allocates this much before it reads any data.
std::uint64_t claimedPcdBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t width = 0, height = 0, points = 0, point_step = 0, fields = 0;
  std::vector<std::uint64_t> sizes, counts;
  auto numbers = [](const std::string& rest) {
    std::vector<std::uint64_t> v;
    std::istringstream ls(rest);
    for (std::string t; ls >> t;) v.push_back(std::strtoull(t.c_str(), nullptr, 10));
    return v;
  };
  for (int lines = 0; lines < 64 && std::getline(in, line); ++lines) {
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp), rest = sp == std::string::npos ? "" : line.substr(sp + 1);
    const std::vector<std::uint64_t> v = numbers(rest);
    if (key == "WIDTH" && !v.empty()) width = std::max(width, v[0]);  // the largest, if given twice
    if (key == "HEIGHT" && !v.empty()) height = std::max(height, v[0]);  // the largest, if given twice
    if (key == "POINTS" && !v.empty()) points = std::max(points, v[0]);  // the largest, if given twice
    if (key == "FIELDS") {
      std::istringstream ls(rest);
      for (std::string t; ls >> t;) ++fields;
    }
    if (key == "SIZE") sizes = v;
    if (key == "COUNT") counts = v;
    if (key == "DATA") break;
  }
  for (std::size_t i = 0; i < sizes.size(); ++i)
    point_step += std::min<std::uint64_t>(sizes[i], 8) * std::min<std::uint64_t>(i < counts.size() ? counts[i] : 1, 1u << 20);
  // Without (or with a short) SIZE line the reader still gives each field some bytes: count 8 per field.
  point_step = std::max(point_step, 8 * std::min<std::uint64_t>(fields, 1u << 16));
  const std::uint64_t n = std::max(points, std::min<std::uint64_t>(width, 1u << 31) * std::min<std::uint64_t>(height, 1u << 31));
  return std::min<std::uint64_t>(n, std::uint64_t(1) << 40) * std::min<std::uint64_t>(point_step, 1u << 24);
}

/// The header's shape, checked before PCL parses it (PCL's reader corrupts memory on some damaged headers):
/// printable lines; FIELDS, SIZE, TYPE, WIDTH, POINTS and DATA present and each key at most once; SIZE, TYPE and
/// COUNT with one valid entry per field; whole numbers for WIDTH, HEIGHT and POINTS; a known DATA kind.
/// Returns "" or what is wrong.
std::string pcdHeaderError(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::map<std::string, std::vector<std::string>> keys;
  auto isNumber = [](const std::string& t) {
    return !t.empty() && t.size() <= 10 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  for (int n = 1; n <= 64 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
        return "header line " + std::to_string(n) + " holds a byte that is not printable text";
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    static const char* const kKeys[] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH",
                                        "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
      return "header line " + std::to_string(n) + ": unknown key '" + key.substr(0, 20) + "'";
    if (keys.count(key)) return "header line " + std::to_string(n) + ": " + key + " given twice";
    std::vector<std::string>& v = keys[key];
    for (std::string t; ls >> t;) v.push_back(t);
    if (key == "DATA") break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"})
    if (!keys.count(k)) return std::string("the header has no ") + k + " line";
  const std::size_t fields = keys["FIELDS"].size();
  if (fields == 0) return "FIELDS names no field";
  if (keys["SIZE"].size() != fields || keys["TYPE"].size() != fields ||
      (keys.count("COUNT") && keys["COUNT"].size() != fields))
    return "SIZE, TYPE and COUNT need one entry per field (" + std::to_string(fields) + ")";
  for (std::size_t i = 0; i < fields; ++i) {
    const std::string& z = keys["SIZE"][i];
    const std::string& t = keys["TYPE"][i];
    if (z != "1" && z != "2" && z != "4" && z != "8") return "SIZE: expected 1, 2, 4 or 8, got '" + z.substr(0, 20) + "'";
    if (t != "I" && t != "U" && t != "F") return "TYPE: expected I, U or F, got '" + t.substr(0, 20) + "'";
    if (keys.count("COUNT")) {
      const std::string& c = keys["COUNT"][i];
      if (!isNumber(c) || std::stoull(c) < 1 || std::stoull(c) > (1u << 20))
        return "COUNT: expected a whole number from 1 to 1048576, got '" + c.substr(0, 20) + "'";
    }
  }
  for (const char* k : {"WIDTH", "HEIGHT", "POINTS"})
    if (keys.count(k) && (keys[k].size() != 1 || !isNumber(keys[k][0]) || std::stoull(keys[k][0]) > 0xffffffffull))
      return std::string(k) + ": expected one whole number";
  if (keys.count("HEIGHT") &&
      std::stoull(keys["WIDTH"][0]) * std::stoull(keys["HEIGHT"][0]) != std::stoull(keys["POINTS"][0]))
    return "POINTS differs from WIDTH x HEIGHT";
  const std::vector<std::string>& d = keys["DATA"];
  if (d.size() != 1 || (d[0] != "ascii" && d[0] != "binary" && d[0] != "binary_compressed"))
    return "DATA: expected ascii, binary or binary_compressed";
  return {};
}

}  // namespace

pcl::PCLPointCloud2 checkPcdFile(const std::string& path) {
  checkInputFile(path, "a PCD file");
  if (const std::string err = pcdHeaderError(path); !err.empty())
    throw std::runtime_error(path + ": cannot read it as a PCD file (" + err + ")");
  std::error_code ec;
  const std::uint64_t file = std::filesystem::file_size(path, ec);
  // At most what the file can hold: its size, or for compressed data (LZF) a hundred times as much.
  if (const std::uint64_t claimed = claimedPcdBytes(path); claimed > 128 * file + (1u << 20))
    throw std::runtime_error(path + ": the header claims " + std::to_string(claimed) +
                             " bytes of point data, more than the file can hold");
  pcl::PCLPointCloud2 header;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = 0;
  unsigned int data_idx = 0;
  int rc = -1;
  {
    const QuietStderr quiet;
    try {
      rc = reader.readHeader(path, header, origin, orientation, version, type, data_idx);
    } catch (const std::exception&) {  // PCL's header parser throws std::out_of_range on some malformed lines
      rc = -1;
    }
  }
  if (rc < 0 || header.fields.empty())
    throw std::runtime_error(path + ": cannot read it as a PCD file (no valid header with FIELDS)");
  const std::uint64_t points = static_cast<std::uint64_t>(header.width) * header.height;
  if (points == 0) throw std::runtime_error(path + ": the cloud is empty (0 points)");
  const std::uint64_t bytes = points * header.point_step;
  const std::uint64_t data = file > data_idx ? file - data_idx : 0;
  auto truncated = [&] {
    return std::runtime_error(path + ": the point data is truncated (the header gives " + std::to_string(points) +
                              " points of " + std::to_string(header.point_step) + " bytes)");
  };
  if (type == 0 && points > data / 2 + 1) throw truncated();  // ASCII: each point takes two characters or more
  if (type == 1 && bytes > data) throw truncated();
  if (type == 2) {
    std::uint32_t sizes[2] = {0, 0};  // compressed, uncompressed
    std::ifstream in(path, std::ios::binary);
    in.seekg(data_idx);
    if (!in.read(reinterpret_cast<char*>(sizes), sizeof(sizes))) throw truncated();
    if (sizes[1] != bytes)
      throw std::runtime_error(path + ": the compressed data's size (" + std::to_string(sizes[1]) +
                               " bytes) disagrees with the header (" + std::to_string(bytes) + " bytes)");
    if (sizes[0] > data - std::min<std::uint64_t>(data, sizeof(sizes))) throw truncated();
  }
  return header;
}

void noPositional(const Args& args) {
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
}

QuietStderr::QuietStderr() {
  std::fflush(stderr);
  saved_ = ::dup(STDERR_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    ::dup2(null, STDERR_FILENO);
    ::close(null);
  }
}

QuietStderr::~QuietStderr() {
  std::fflush(stderr);
  if (saved_ >= 0) {
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
  }
}

cv::Mat readImage(const std::string& path, int flags) {
  checkInputFile(path, "an image");
  cv::Mat m;
  try {
    QuietStderr quiet;
    m = cv::imread(path, flags);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) throw std::runtime_error(path + ": cannot read the image (not a PNG, JPEG, TIFF, ... or damaged)");
  return m;
}

}  // namespace tricam::cli
