// tricam — private: opening the project's YAML/XML/JSON files (rigs, hardware sections, scenes) with OpenCV's
// FileStorage, with errors that name the line instead of OpenCV's internals.
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

namespace tricam {
namespace detail {

/** \brief Opens `path` (a `what` file: "rig", "scene") for reading into `fs`. Returns an empty string on success,
 * else what went wrong, to follow "<path>: ": "cannot open the rig file", "malformed rig file: line 5: missing ,
 * between the elements", ...
 *
 * OpenCV's YAML reader requires a first line "%YAML:1.0" (or "%YAML 1.x"). YAML without it — written by hand, or
 * by another tool — is read as YAML as well: the directive is supplied, and the line numbers in errors are those
 * of the file. XML (first character '<'), JSON ('{') and gzip-compressed files (".gz") go to OpenCV unchanged. */
std::string openForReading(const std::string& path, const std::string& what, cv::FileStorage& fs);

/// `node[key]`, or an empty node when `node` is not a mapping (where OpenCV's operator[] throws an assertion).
cv::FileNode child(const cv::FileNode& node, const std::string& key);

/// What an OpenCV exception says went wrong, without OpenCV's version, source file, line and function.
std::string errorText(const cv::Exception& e);

}  // namespace detail
}  // namespace tricam
