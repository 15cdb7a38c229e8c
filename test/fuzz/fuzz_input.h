// tricam fuzz targets — turning one fuzz input into the files a reader opens.
//
// The readers under test take paths, so each input is written to a private scratch directory first. Inputs
// that stand for several files (a recording) use a simple archive: sections that start with a line
//   "=== tricam-file NAME"
// followed by the file's bytes up to the next such line. NAME is a plain file name ([A-Za-z0-9._-], at most 64
// characters, not "." or ".."); sections with any other name are skipped, so an input never writes outside the
// scratch directory.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace tricam::fuzz {

/// The scratch directory of this process (under $TMPDIR or /dev/shm or /tmp), created on first use and
/// emptied by reset().
class Scratch {
 public:
  static Scratch& instance() {
    static Scratch s;
    return s;
  }
  const std::string& dir() const { return dir_; }
  /// Removes everything in the scratch directory.
  void reset() const {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir_, ec)) std::filesystem::remove_all(e.path(), ec);
  }
  /// Writes `bytes` to dir()/name and returns the path.
  std::string write(const std::string& name, std::string_view bytes) const {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

 private:
  Scratch() {
    const char* tmp = std::getenv("TMPDIR");
    std::string base = tmp && *tmp ? tmp : (std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp");
    dir_ = base + "/tricam-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string dir_;
};

inline std::string_view bytesOf(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline bool plainFileName(std::string_view name) {
  if (name.empty() || name.size() > 64 || name == "." || name == "..") return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
          c == '-'))
      return false;
  return true;
}

constexpr std::string_view kSection = "=== tricam-file ";

/// Splits an archive into (name, bytes) sections; bytes before the first section are ignored.
inline std::vector<std::pair<std::string, std::string_view>> unpack(std::string_view in) {
  std::vector<std::pair<std::string, std::string_view>> files;
  std::size_t pos = in.rfind(kSection, 0) == 0 ? 0 : in.find(std::string("\n").append(kSection));
  if (pos != 0 && pos != std::string_view::npos) ++pos;
  while (pos != std::string_view::npos && pos < in.size()) {
    const std::size_t name_begin = pos + kSection.size();
    const std::size_t eol = in.find('\n', name_begin);
    if (eol == std::string_view::npos) break;
    const std::string_view name = in.substr(name_begin, eol - name_begin);
    std::size_t next = in.find(std::string("\n").append(kSection), eol);
    const std::size_t end = next == std::string_view::npos ? in.size() : next;
    if (plainFileName(name)) files.emplace_back(std::string(name), in.substr(eol + 1, end - eol - 1));
    pos = next == std::string_view::npos ? next : next + 1;
  }
  return files;
}

/// Packs files into an archive that unpack() reads back (used to build seed inputs).
inline std::string pack(const std::vector<std::pair<std::string, std::string>>& files) {
  std::string out;
  for (const auto& [name, bytes] : files) {
    if (!out.empty()) out += '\n';
    out.append(kSection).append(name).append("\n").append(bytes);
  }
  return out;
}

/// Empties the scratch directory, creates `sub` in it and writes the archive's files there; returns its path.
inline std::string unpackInto(const std::string& sub, std::string_view archive) {
  Scratch& s = Scratch::instance();
  s.reset();
  const std::string dir = s.dir() + "/" + sub;
  std::filesystem::create_directories(dir);
  for (const auto& [name, bytes] : unpack(archive))
    std::ofstream(dir + "/" + name, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return dir;
}

/// Stops the process (a finding) when an error is not one a user should see: an exception that is not a
/// std::runtime_error (std::logic_error from a parser's std::stoi, say), an OpenCV or allocation failure that
/// escaped translation, or a message carrying a source location.
[[noreturn]] inline void finding(const char* kind, const char* what) {
  std::fprintf(stderr, "finding: %s: %s\n", kind, what);
  std::abort();
}

/// Stops on a message with OpenCV's or PCL's own text in it ("OpenCV(4.6.0) ./modules/...: error: (-215...",
/// "... @ 127 : ..."), unless that text comes from the input itself (a message may quote what it rejects).
inline void checkMessage(const char* what, std::string_view input) {
  const std::string_view m(what);
  if (m.empty()) finding("empty error message", what);
  auto quoted = [&](std::size_t at, std::size_t len) { return input.find(m.substr(at, len)) != std::string_view::npos; };
  for (std::size_t at = m.find("OpenCV("); at != std::string_view::npos; at = m.find("OpenCV(", at + 1))
    if (at + 7 < m.size() && m[at + 7] >= '0' && m[at + 7] <= '9' && !quoted(at, 8))
      finding("OpenCV message passed through", what);
  if (const std::size_t at = m.find(": error: (-"); at != std::string_view::npos && !quoted(at, 11))
    finding("OpenCV message passed through", what);
  for (std::size_t at = m.find(" @ "); at != std::string_view::npos; at = m.find(" @ ", at + 1))
    if (at + 3 < m.size() && m[at + 3] >= '0' && m[at + 3] <= '9' && !quoted(at, 4))
      finding("source location in message", what);
}

/// Runs `f`, accepting the errors a reader documents (std::runtime_error with a clean message).
template <class F>
void expectCleanErrors(std::string_view input, F&& f) {
  try {
    f();
  } catch (const cv::Exception& e) {
    finding("cv::Exception", e.what());
  } catch (const std::runtime_error& e) {
    checkMessage(e.what(), input);
  } catch (const std::bad_alloc& e) {
    finding("std::bad_alloc", e.what());
  } catch (const std::exception& e) {
    finding("unexpected exception type", e.what());
  }
}

}  // namespace tricam::fuzz
