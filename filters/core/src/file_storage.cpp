// tricam — private: openForReading (see file_storage.h).
#include <tricam/core/file_storage.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include <opencv2/core.hpp>

namespace tricam {
namespace detail {
namespace {

/// OpenCV's parser reports "<source>(<line>): <message>" in cv::Exception::func (and the parser function's name
/// in err); anything else in err. `shift` is subtracted from the line (the supplied directive line).
std::string describe(const cv::Exception& e, int shift) {
  const std::string& f = e.func;
  const std::size_t close = f.find("): ");
  const std::size_t open = close == std::string::npos ? std::string::npos : f.rfind('(', close);
  if (open != std::string::npos) {
    const std::string digits = f.substr(open + 1, close - open - 1);
    if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos) {
      std::string msg = f.substr(close + 3);
      if (!msg.empty()) msg[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(msg[0])));
      return "line " + std::to_string(std::max(1, std::atoi(digits.c_str()) - shift)) + ": " + msg;
    }
  }
  return e.err.empty() ? e.msg : e.err;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string openForReading(const std::string& path, const std::string& what, cv::FileStorage& fs) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return "a directory, not a " + what + " file";
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open the " + what + " file";
  const std::string malformed = "malformed " + what + " file: ";
  int shift = 0;  // lines supplied before the file's first
  try {
    if (endsWith(path, ".gz")) {
      if (!fs.open(path, cv::FileStorage::READ)) return malformed + "not readable as YAML, XML or JSON";
      return {};
    }
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return "cannot read the " + what + " file";
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // a UTF-8 byte order mark
    const std::size_t first = text.find_first_not_of(" \t\r\n");
    if (first == std::string::npos) return "empty " + what + " file (expected YAML, XML or JSON)";
    int format = cv::FileStorage::FORMAT_YAML;
    if (text[first] == '<') {
      format = cv::FileStorage::FORMAT_XML;
    } else if (text[first] == '{') {
      format = cv::FileStorage::FORMAT_JSON;
    } else if (text.compare(first, 5, "%YAML") != 0) {  // plain YAML: supply the directive OpenCV requires
      text.insert(0, "%YAML:1.0\n");
      shift = 1;
    }
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | format))
      return malformed + "not readable as YAML, XML or JSON";
  } catch (const cv::Exception& e) {
    return malformed + describe(e, shift);
  } catch (const std::ios_base::failure&) {  // a read error (libstdc++'s filebuf throws on EIO)
    return "cannot read the " + what + " file";
  }
  return {};
}

}  // namespace detail
}  // namespace tricam
