// tricam — private: openForReading (see file_storage.h).
#include <tricam/core/file_storage.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string_view>
#include <vector>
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
  return e.err.empty() ? std::string("unreadable content") : e.err;
}

/** \brief Checks YAML text against the shape of tricam's files before OpenCV's parser sees it: one document,
 * a mapping at the top level. OpenCV 4.6's YAML parser loops forever when a second document does not start
 * with "---" (a line at column 0 that begins with '-' or "..." after the first mapping), reads before its
 * buffer on an empty key, and recurses without bound into nested collections; input of those shapes is
 * rejected here with its line number. Returns "" when the text may be parsed. `shift` lines were supplied. */
std::string yamlShapeError(const std::string& text, int shift) {
  constexpr int kMaxDepth = 64;  // nested flow collections or indentation levels; tricam's files use 4
  int line = 0, depth = 0;
  bool seen_content = false, directive_allowed = true, marker_allowed = true;
  std::vector<int> indents;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view l(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line;
    const std::string at = "line " + std::to_string(std::max(1, line - shift)) + ": ";
    const std::size_t first = l.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || l[first] == '#') continue;
    const char c = l[first];
    if (c == '%') {
      if (!directive_allowed || first != 0) return at + "a directive ('%') is allowed only on the first line";
      directive_allowed = false;
      continue;
    }
    directive_allowed = false;
    if (first == 0 && l.compare(0, 3, "---") == 0 && l.find_first_not_of(" \t\r", 3) == std::string_view::npos) {
      if (!marker_allowed) return at + "one document per file: a second '---' is not supported";
      marker_allowed = false;
      continue;
    }
    marker_allowed = false;
    if (c == ':') return at + "a key is missing before ':'";
    if (first == 0 && !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '"' || c == '\''))
      return at + "expected a key at the start of the line (the file holds one mapping)";
    if (!seen_content && first != 0) return at + "expected the first key at the start of the line";
    seen_content = true;
    while (!indents.empty() && indents.back() > static_cast<int>(first)) indents.pop_back();
    if (indents.empty() || indents.back() < static_cast<int>(first)) indents.push_back(static_cast<int>(first));
    if (static_cast<int>(indents.size()) > kMaxDepth) return at + "nested too deeply";
    for (std::size_t i = first; i < l.size(); ++i) {
      const char ch = l[i];
      if (ch == '#' && (l[i - 1] == ' ' || l[i - 1] == '\t')) break;  // a comment (i > first here)
      if (ch == ']' || ch == '}') depth = std::max(0, depth - 1);
      if (ch == '[' || ch == '{') ++depth;
      if (depth > kMaxDepth) return at + "nested too deeply";
      if (ch == '[' || ch == '{' || ch == ',') {
        const std::size_t k = l.find_first_not_of(' ', i + 1);
        if (k != std::string_view::npos && l[k] == ':') return at + "a key is missing before ':'";
      }
    }
  }
  return {};
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

cv::FileNode child(const cv::FileNode& node, const std::string& key) {
  return node.isMap() ? node[key] : cv::FileNode();
}

std::string errorText(const cv::Exception& e) { return describe(e, 0); }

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
    if (format == cv::FileStorage::FORMAT_YAML)
      if (const std::string err = yamlShapeError(text, shift); !err.empty()) return malformed + err;
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | format))
      return malformed + "not readable as YAML, XML or JSON";
  } catch (const cv::Exception& e) {
    return malformed + describe(e, shift);
  } catch (const std::ios_base::failure&) {  // a read error (libstdc++'s filebuf throws on EIO)
    return "cannot read the " + what + " file";
  } catch (const std::exception&) {
    // OpenCV's parser fails this way (std::length_error, for one) on some damaged input it does not diagnose.
    return malformed + "not readable as YAML, XML or JSON (the parser gave up)";
  }
  return {};
}

}  // namespace detail
}  // namespace tricam
