// tricam — virtual rig: PLY / OBJ mesh loading with tricam's own parsers (no third-party reader: the
// loader must reject any malformed file with a GeometryError, never abort, over-allocate or read out of
// bounds, since scene files name meshes from anywhere).
//
// * The whole file is read into memory once and parsed from that buffer; every read is bounds-checked.
// * PLY: formats ascii 1.0, binary_little_endian 1.0 and binary_big_endian 1.0; 'comment' and 'obj_info'
//   header lines; any elements in any order (unknown ones, and unknown properties, are read and dropped);
//   vertex properties of every PLY scalar type, x, y, z required; texture coordinates from the first
//   complete pair of u/v, s/t, texture_u/texture_v, texture_s/texture_t; faces from the 'face' element's
//   list property 'vertex_indices' (or 'vertex_index'), any integer count and index types. Before anything
//   is allocated the header's element counts are checked against the bytes that follow it (a binary
//   element needs the sum of its property sizes, an ascii one at least two bytes per value).
// * OBJ: 'v x y z [w]' (further numbers on the line, e.g. vertex colours, are ignored), 'vt u [v [w]]',
//   'f' with corners v, v/vt, v/vt/vn or v//vn and 1-based or negative (relative) indices; comments ('#'),
//   'vn', 'o', 'g', 's', 'usemtl', 'mtllib' and unknown statements are ignored; a line ending in a
//   backslash continues on the next line.
// * A face has 3 to kMaxCorners corners and is fan-triangulated: (v0, v1, v2), (v0, v2, v3), …
// * OBJ uvs are per face corner and are used only when every corner of every face has one; a vertex used
//   with different uvs is duplicated so that the result has one uv per vertex.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include <tricam/sim/raycast.h>

namespace tricam {
namespace sim {
namespace {

/// Most corners a face may have (a bound on the allocation per face and on hostile list counts).
constexpr std::size_t kMaxCorners = 1000;
/// Most vertices a mesh may have: its faces index them with int.
constexpr std::uint64_t kMaxVertices = static_cast<std::uint64_t>(std::numeric_limits<int>::max());

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw GeometryError("loadMesh: '" + path + "': " + what);
}

std::string lowerExtension(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// A token of the file for an error message: printable ASCII only (others shown as '?'), at most 40
/// characters, so that the message stays one readable line whatever the file holds.
std::string quote(std::string_view tok) {
  std::string s = "'";
  for (std::size_t i = 0; i < tok.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(tok[i]);
    s += c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
  }
  if (tok.size() > 40) s += "…";
  return s + "'";
}

std::string lineAt(std::size_t line) { return "line " + std::to_string(line) + ": "; }

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file (" + std::string(std::strerror(errno)) + ")");
  std::string data;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof(chunk)) || in.gcount() > 0) data.append(chunk, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) fail(path, "cannot read the file (" + std::string(std::strerror(errno)) + ")");
  return data;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

/// Splits `line` at blanks (space, tab, \r, \v, \f).
std::vector<std::string_view> splitBlanks(std::string_view line) {
  std::vector<std::string_view> toks;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > b) toks.push_back(line.substr(b, i - b));
  }
  return toks;
}

// Locale-independent number parsing of a whole token (std::from_chars; a leading '+' is accepted).
std::string_view dropPlus(std::string_view tok) {
  return tok.size() > 1 && tok[0] == '+' && tok[1] != '-' && tok[1] != '+' ? tok.substr(1) : tok;
}

template <class T>
bool parseNumber(std::string_view tok, T& out) {
  tok = dropPlus(tok);
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>)
    r = std::from_chars(tok.data(), end, out, std::chars_format::general);
  else
    r = std::from_chars(tok.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

/// A float token; one below float's range (e.g. 1e-50) reads as (signed) zero, one above it is an error.
bool parseFloat(std::string_view tok, float& out) {
  if (parseNumber(tok, out)) return true;
  double d;
  if (!parseNumber(tok, d) || !(std::fabs(d) <= std::numeric_limits<float>::max())) return false;
  out = static_cast<float>(d);
  return true;
}

/// double → float without undefined behaviour: magnitudes beyond float's range become ±infinity.
float toFloat(double d) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (d > kMax) return std::numeric_limits<float>::infinity();
  if (d < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(d);
}

/// Polygons as parsed: corner indices (0-based, not yet range-checked) of face f at [begin[f], begin[f+1]).
struct Polygons {
  std::vector<std::int64_t> index;
  std::vector<std::size_t> begin{0};
  std::size_t size() const { return begin.size() - 1; }
  std::size_t corners(std::size_t f) const { return begin[f + 1] - begin[f]; }
};

struct ParsedMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector2f> uvs;  // PLY: one per vertex or none
  Polygons polygons;
  // OBJ only: the vt list and, per corner of `polygons`, its vt index (−1 where the corner has none).
  std::vector<Eigen::Vector2f> vt;
  std::vector<int> cornerVt;
};

// ---------------------------------------------------------------------------------------------------------
// PLY
// ---------------------------------------------------------------------------------------------------------

enum class PlyType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool plyTypeFromName(std::string_view s, PlyType& t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& n : kNames) {
    if (s == n.first) {
      t = n.second;
      return true;
    }
  }
  return false;
}

std::size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}

bool plyIsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

const char* plyTypeName(PlyType t) {
  static const char* const kNames[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
  return kNames[static_cast<int>(t)];
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the item type of a list
  bool list = false;
  PlyType countType = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
  std::size_t line = 0;  // header line of its 'element' statement
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t dataOffset = 0;  // first byte after the end_header line
  std::size_t lines = 0;       // header lines, end_header included
};

PlyHeader parsePlyHeader(const std::string& path, const std::string& data) {
  PlyHeader h;
  std::size_t pos = 0;
  bool haveFormat = false, ended = false;
  while (!ended) {
    if (pos >= data.size()) fail(path, "the PLY header has no 'end_header' line");
    const std::size_t nl = data.find('\n', pos);
    const std::size_t stop = nl == std::string::npos ? data.size() : nl;
    std::string_view line(data.data() + pos, stop - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl == std::string::npos ? data.size() : nl + 1;
    const std::size_t no = ++h.lines;
    const std::string at = lineAt(no);

    if (no == 1) {
      if (line != "ply") fail(path, "not a PLY file (the first line is not 'ply')");
      continue;
    }
    const std::vector<std::string_view> t = splitBlanks(line);
    if (t.empty()) fail(path, at + "empty line in the PLY header");
    const std::string_view key = t[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (haveFormat) fail(path, at + "a second 'format' line");
      if (t.size() != 3) fail(path, at + "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (t[1] == "ascii") h.format = PlyFormat::kAscii;
      else if (t[1] == "binary_little_endian") h.format = PlyFormat::kBinaryLittle;
      else if (t[1] == "binary_big_endian") h.format = PlyFormat::kBinaryBig;
      else fail(path, at + "unknown PLY format " + quote(t[1]));
      if (t[2] != "1.0") fail(path, at + "unsupported PLY version " + quote(t[2]) + " (expected 1.0)");
      haveFormat = true;
    } else if (key == "element") {
      if (!haveFormat) fail(path, at + "'element' before the 'format' line");
      if (t.size() != 3) fail(path, at + "expected 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(t[1]);
      e.line = no;
      if (!parseNumber(t[2], e.count)) fail(path, at + "bad element count " + quote(t[2]));
      for (const auto& other : h.elements)
        if (other.name == e.name && (e.name == "vertex" || e.name == "face"))
          fail(path, at + "a second '" + e.name + "' element");
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) fail(path, at + "'property' before any 'element'");
      PlyProperty p;
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5) fail(path, at + "expected 'property list <count type> <item type> <name>'");
        if (!plyTypeFromName(t[2], p.countType)) fail(path, at + "unknown property type " + quote(t[2]));
        if (!plyTypeFromName(t[3], p.type)) fail(path, at + "unknown property type " + quote(t[3]));
        if (!plyIsInteger(p.countType))
          fail(path, at + "the count type of list " + quote(t[4]) + " is not an integer type");
        p.list = true;
        p.name = std::string(t[4]);
      } else {
        if (t.size() != 3) fail(path, at + "expected 'property <type> <name>'");
        if (!plyTypeFromName(t[1], p.type)) fail(path, at + "unknown property type " + quote(t[1]));
        p.name = std::string(t[2]);
      }
      PlyElement& e = h.elements.back();
      for (const auto& q : e.props)
        if (q.name == p.name) fail(path, at + "element " + quote(e.name) + " has two properties " + quote(p.name));
      e.props.push_back(std::move(p));
    } else if (key == "end_header") {
      if (t.size() != 1) fail(path, at + "unexpected text after 'end_header'");
      if (!haveFormat) fail(path, "the PLY header has no 'format' line");
      ended = true;
    } else {
      fail(path, at + "unknown PLY header keyword " + quote(key));
    }
  }
  h.dataOffset = pos;
  return h;
}

/// Reads PLY scalars and list counts from the data section, ascii or binary, bounds-checked.
class PlyData {
 public:
  PlyData(const std::string& path, const std::string& data, const PlyHeader& h)
      : path_(path), p_(data.data() + h.dataOffset), end_(data.data() + data.size()), format_(h.format),
        line_(h.lines + 1) {}

  bool ascii() const { return format_ == PlyFormat::kAscii; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  /// Context for messages: the ascii line, or nothing in binary.
  std::string at() const { return ascii() ? lineAt(line_) : std::string(); }
  void setContext(const PlyElement* e, std::uint64_t index) {
    element_ = e;
    index_ = index;
  }

  /// One value of type t (exact as double for every PLY type).
  double scalar(PlyType t) {
    if (ascii()) return asciiScalar(t);
    const std::size_t n = plySize(t);
    if (remaining() < n) truncated();
    std::uint64_t u = 0;
    const auto* b = reinterpret_cast<const unsigned char*>(p_);
    if (format_ == PlyFormat::kBinaryLittle)
      for (std::size_t i = n; i-- > 0;) u = (u << 8) | b[i];
    else
      for (std::size_t i = 0; i < n; ++i) u = (u << 8) | b[i];
    p_ += n;
    switch (t) {
      case PlyType::kInt8: return u >= 0x80u ? static_cast<double>(u) - 256.0 : static_cast<double>(u);
      case PlyType::kUint8:
      case PlyType::kUint16:
      case PlyType::kUint32: return static_cast<double>(u);
      case PlyType::kInt16: return u >= 0x8000u ? static_cast<double>(u) - 65536.0 : static_cast<double>(u);
      case PlyType::kInt32:
        return u >= 0x80000000u ? static_cast<double>(u) - 4294967296.0 : static_cast<double>(u);
      case PlyType::kFloat32: {
        const auto bits = static_cast<std::uint32_t>(u);
        float f;
        std::memcpy(&f, &bits, sizeof(f));
        return f;
      }
      case PlyType::kFloat64: {
        double d;
        std::memcpy(&d, &u, sizeof(d));
        return d;
      }
    }
    return 0;
  }

  /// A list count (of an integer type): non-negative, and its items must fit in the data that is left.
  std::uint64_t listCount(const PlyProperty& p) {
    const double c = scalar(p.countType);
    if (c < 0) fail(path_, at() + where() + "list " + quote(p.name) + " has a negative count");
    const auto n = static_cast<std::uint64_t>(c);
    // Binary: n items of the item size; ascii: at least one digit and a separator each.
    const std::uint64_t per = ascii() ? 1 : plySize(p.type);
    if (n > 0 && n > (remaining() + (ascii() ? 1 : 0)) / per) truncated();
    return n;
  }

  /// Skips n list items of type t (ascii: parsing them, so that a malformed value is still reported).
  void skip(PlyType t, std::uint64_t n) {
    if (!ascii()) {
      const std::uint64_t bytes = n * plySize(t);  // listCount() bounded n by the bytes left
      if (bytes > remaining()) truncated();
      p_ += bytes;
      return;
    }
    for (std::uint64_t i = 0; i < n; ++i) asciiScalar(t);
  }

  /// Ascii: nothing but blanks may follow the last element.
  void expectEnd() {
    if (!ascii()) return;
    std::string_view tok;
    if (nextToken(tok)) fail(path_, at() + "unexpected data " + quote(tok) + " after the last element");
  }

  [[noreturn]] void truncated() const {
    fail(path_, at() + "the data ends inside " + (element_ ? elementName() : std::string("the elements")) +
                    " (truncated file, or the header's counts are wrong)");
  }

  /// "element 'vertex' 12" for messages.
  std::string elementName() const { return "element " + quote(element_->name) + " " + std::to_string(index_); }
  /// "element 'vertex' 12: " for messages, or nothing outside the elements.
  std::string where() const { return element_ ? elementName() + ": " : std::string(); }

 private:
  bool nextToken(std::string_view& tok) {
    while (p_ < end_ && isSpace(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ == end_) return false;
    const char* b = p_;
    while (p_ < end_ && !isSpace(*p_)) ++p_;
    tok = std::string_view(b, static_cast<std::size_t>(p_ - b));
    return true;
  }

  double asciiScalar(PlyType t) {
    std::string_view tok;
    if (!nextToken(tok)) truncated();
    auto bad = [&]() {
      fail(path_, at() + where() + quote(tok) + " is not a valid " + plyTypeName(t) + " value");
    };
    switch (t) {
      case PlyType::kFloat32: {
        float f;
        if (!parseFloat(tok, f)) bad();
        return f;
      }
      case PlyType::kFloat64: {
        double d;
        if (!parseNumber(tok, d)) bad();
        return d;
      }
      default: {
        long long v;
        if (!parseNumber(tok, v)) bad();
        long long lo = 0, hi = 0;
        switch (t) {
          case PlyType::kInt8: lo = -128, hi = 127; break;
          case PlyType::kUint8: hi = 255; break;
          case PlyType::kInt16: lo = -32768, hi = 32767; break;
          case PlyType::kUint16: hi = 65535; break;
          case PlyType::kInt32: lo = -2147483648LL, hi = 2147483647LL; break;
          default: hi = 4294967295LL; break;
        }
        if (v < lo || v > hi) bad();
        return static_cast<double>(v);
      }
    }
  }

  const std::string& path_;
  const char* p_;
  const char* end_;
  PlyFormat format_;
  std::size_t line_;
  const PlyElement* element_ = nullptr;
  std::uint64_t index_ = 0;
};

int findProperty(const PlyElement& e, const char* name) {
  for (std::size_t k = 0; k < e.props.size(); ++k)
    if (e.props[k].name == name) return static_cast<int>(k);
  return -1;
}

ParsedMesh parsePly(const std::string& path, const std::string& data) {
  const PlyHeader h = parsePlyHeader(path, data);
  PlyData in(path, data, h);

  // Every element count against the bytes after the header, before anything is allocated.
  {
    const std::uint64_t avail = in.remaining() + (in.ascii() ? 1 : 0);
    std::uint64_t need = 0;
    for (const auto& e : h.elements) {
      std::uint64_t per = 0;
      for (const auto& p : e.props) per += in.ascii() ? 2 : plySize(p.list ? p.countType : p.type);
      if (per == 0 || e.count == 0) continue;
      if (e.count > (avail - need) / per) {
        fail(path, lineAt(e.line) + "the header declares " + std::to_string(e.count) + " " + quote(e.name) +
                       " elements of at least " + std::to_string(per) + " bytes each but only " +
                       std::to_string(in.remaining()) + " bytes of data follow it");
      }
      need += e.count * per;
    }
  }

  ParsedMesh m;
  for (const auto& e : h.elements) {
    const bool isVertex = e.name == "vertex", isFace = e.name == "face";
    int ix = -1, iy = -1, iz = -1, iu = -1, iv = -1, iList = -1;
    if (isVertex) {
      if (e.count > kMaxVertices) fail(path, lineAt(e.line) + "too many vertices (" + std::to_string(e.count) + ")");
      ix = findProperty(e, "x"), iy = findProperty(e, "y"), iz = findProperty(e, "z");
      if (e.count > 0 && (ix < 0 || iy < 0 || iz < 0)) fail(path, "the vertices have no x, y, z properties");
      for (const int k : {ix, iy, iz})
        if (k >= 0 && e.props[static_cast<std::size_t>(k)].list)
          fail(path, lineAt(e.line) + "vertex property '" + e.props[static_cast<std::size_t>(k)].name + "' is a list");
      static const char* const kUvNames[][2] = {
          {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
      for (const auto& names : kUvNames) {
        const int a = findProperty(e, names[0]), b = findProperty(e, names[1]);
        if (a < 0 || b < 0 || e.props[static_cast<std::size_t>(a)].list || e.props[static_cast<std::size_t>(b)].list)
          continue;
        iu = a, iv = b;
        break;
      }
      m.vertices.resize(static_cast<std::size_t>(e.count));
      if (iu >= 0) m.uvs.resize(static_cast<std::size_t>(e.count));
    } else if (isFace) {
      iList = findProperty(e, "vertex_indices");
      if (iList < 0) iList = findProperty(e, "vertex_index");
      if (iList >= 0) {
        const PlyProperty& p = e.props[static_cast<std::size_t>(iList)];
        if (!p.list) fail(path, lineAt(e.line) + "the face property '" + p.name + "' is not a list");
        if (!plyIsInteger(p.type))
          fail(path, lineAt(e.line) + "the face list '" + p.name + "' has a non-integer index type");
      } else if (e.count > 0) {
        fail(path, lineAt(e.line) + "the face element has no 'vertex_indices' list");
      }
      m.polygons.begin.reserve(static_cast<std::size_t>(e.count) + 1);
    }

    std::vector<double> values(e.props.size(), 0.0);
    for (std::uint64_t i = 0; i < e.count && !e.props.empty(); ++i) {
      in.setContext(&e, i);
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        if (!p.list) {
          values[k] = in.scalar(p.type);
          continue;
        }
        const std::uint64_t n = in.listCount(p);
        if (static_cast<int>(k) != iList) {
          in.skip(p.type, n);
          continue;
        }
        const std::size_t face = m.polygons.size();
        if (n < 3 || n > kMaxCorners) {
          fail(path, in.at() + "face " + std::to_string(face) + " has " + std::to_string(n) + " vertices (need ≥ 3" +
                         (n > kMaxCorners ? ", at most " + std::to_string(kMaxCorners) : std::string()) + ")");
        }
        for (std::uint64_t c = 0; c < n; ++c) m.polygons.index.push_back(static_cast<std::int64_t>(in.scalar(p.type)));
        m.polygons.begin.push_back(m.polygons.index.size());
      }
      if (isVertex) {
        const auto vi = static_cast<std::size_t>(i);
        const auto get = [&](int k) { return toFloat(values[static_cast<std::size_t>(k)]); };
        m.vertices[vi] = Eigen::Vector3f(get(ix), get(iy), get(iz));
        if (iu >= 0) m.uvs[vi] = Eigen::Vector2f(get(iu), get(iv));
      }
    }
  }
  in.setContext(nullptr, 0);
  in.expectEnd();
  return m;
}

// ---------------------------------------------------------------------------------------------------------
// OBJ
// ---------------------------------------------------------------------------------------------------------

ParsedMesh parseObj(const std::string& path, const std::string& data) {
  ParsedMesh m;
  std::size_t pos = 0, lineNo = 0;
  std::string joined;  // a logical line made of continued physical lines
  std::vector<float> nums;
  while (pos < data.size()) {
    // One logical line: physical lines joined while they end in a backslash.
    const std::size_t first = lineNo + 1;
    std::string_view line;
    bool continued = false;
    joined.clear();
    do {
      const std::size_t nl = data.find('\n', pos);
      const std::size_t stop = nl == std::string::npos ? data.size() : nl;
      std::string_view phys(data.data() + pos, stop - pos);
      pos = nl == std::string::npos ? data.size() : nl + 1;
      ++lineNo;
      if (!phys.empty() && phys.back() == '\r') phys.remove_suffix(1);
      continued = !phys.empty() && phys.back() == '\\' && pos < data.size();
      if (continued) phys.remove_suffix(1);
      if (continued || !joined.empty()) {
        joined.append(phys.data(), phys.size());
        joined += ' ';
        line = joined;
      } else {
        line = phys;
      }
    } while (continued);
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    const std::vector<std::string_view> t = splitBlanks(line);
    if (t.empty()) continue;
    const std::string at = lineAt(first);
    const std::string_view key = t[0];

    auto numbers = [&](std::size_t lo, std::size_t hi, const char* form) {
      if (t.size() - 1 < lo || t.size() - 1 > hi) fail(path, at + "expected '" + form + "'");
      nums.assign(t.size() - 1, 0.f);
      for (std::size_t k = 1; k < t.size(); ++k)
        if (!parseFloat(t[k], nums[k - 1])) fail(path, at + quote(t[k]) + " is not a number");
    };

    if (key == "v") {
      numbers(3, 7, "v x y z [w]");
      if (m.vertices.size() >= kMaxVertices) fail(path, at + "too many vertices");
      m.vertices.emplace_back(nums[0], nums[1], nums[2]);
    } else if (key == "vt") {
      numbers(1, 3, "vt u [v [w]]");
      m.vt.emplace_back(nums[0], nums.size() > 1 ? nums[1] : 0.f);  // "vt u" is legal (1-D texture)
    } else if (key == "f") {
      const std::size_t face = m.polygons.size();
      const std::size_t n = t.size() - 1;
      if (n < 3 || n > kMaxCorners) {
        fail(path, at + "face " + std::to_string(face) + " has " + std::to_string(n) + " vertices (need ≥ 3" +
                       (n > kMaxCorners ? ", at most " + std::to_string(kMaxCorners) : std::string()) + ")");
      }
      for (std::size_t k = 1; k < t.size(); ++k) {
        // v, v/vt, v/vt/vn or v//vn
        constexpr auto npos = std::string_view::npos;
        const std::string_view c = t[k];
        const std::size_t s1 = c.find('/');
        const std::size_t s2 = s1 == npos ? s1 : c.find('/', s1 + 1);
        if (s2 != npos && c.find('/', s2 + 1) != npos) fail(path, at + "bad face corner " + quote(c));
        const std::string_view fv = c.substr(0, s1);
        const std::string_view fvt =
            s1 == npos ? std::string_view() : c.substr(s1 + 1, s2 == npos ? npos : s2 - s1 - 1);
        const std::string_view fvn = s2 == npos ? std::string_view() : c.substr(s2 + 1);
        long long iv = 0, ivt = 0, ivn = 0;
        if (!parseNumber(fv, iv) || (!fvt.empty() && !parseNumber(fvt, ivt)) ||
            (s2 != npos && !parseNumber(fvn, ivn)))
          fail(path, at + "bad face corner " + quote(c));
        // 1-based; negative counts back from the latest 'v' (−1 is the latest). 0 maps to −1, reported later.
        const auto nv = static_cast<long long>(m.vertices.size());
        m.polygons.index.push_back(iv < 0 ? nv + iv : iv - 1);
        int vt = -1;
        if (!fvt.empty()) {
          const auto nvt = static_cast<long long>(m.vt.size());
          const long long j = ivt < 0 ? nvt + ivt : ivt - 1;
          if (j < 0 || j >= nvt) {
            fail(path, at + "face " + std::to_string(face) + " references texture coordinate " + std::to_string(ivt) +
                           " but only " + std::to_string(nvt) + " 'vt' lines precede it");
          }
          vt = static_cast<int>(j);
        }
        m.cornerVt.push_back(vt);
      }
      m.polygons.begin.push_back(m.polygons.index.size());
    }
    // vn, o, g, s, usemtl, mtllib, l, p and anything else: not needed for the mesh.
  }
  return m;
}

/// Range-checks the corner indices, applies OBJ uvs (duplicating vertices used with different uvs) and
/// fan-triangulates.
TriangleMesh assemble(const std::string& path, ParsedMesh&& pm, bool obj) {
  TriangleMesh mesh;
  mesh.vertices = std::move(pm.vertices);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) fail(path, "vertex " + std::to_string(i) + " is not finite");

  const Polygons& poly = pm.polygons;
  if (poly.size() == 0) fail(path, "the file has no faces");
  const std::size_t nv = mesh.vertices.size();
  std::vector<int> corners(poly.index.size());
  for (std::size_t f = 0; f < poly.size(); ++f) {
    for (std::size_t k = poly.begin[f]; k < poly.begin[f + 1]; ++k) {
      const std::int64_t v = poly.index[k];
      if (v < 0 || static_cast<std::uint64_t>(v) >= nv) {
        fail(path, "face " + std::to_string(f) + " references vertex " + std::to_string(v) + " but the file has " +
                       std::to_string(nv) + " vertices");
      }
      corners[k] = static_cast<int>(v);
    }
  }

  if (!obj) {
    mesh.uvs = std::move(pm.uvs);
  } else {
    const bool complete =
        !pm.vt.empty() && std::find(pm.cornerVt.begin(), pm.cornerVt.end(), -1) == pm.cornerVt.end();
    if (complete) {
      // Give each vertex the uv of its first use; a later use with a different uv gets a duplicate vertex.
      std::vector<int> vtOf(nv, -1);
      std::map<std::pair<int, int>, int> duplicate;  // (vertex, vt) → new vertex
      mesh.uvs.assign(nv, Eigen::Vector2f::Zero());
      for (std::size_t k = 0; k < corners.size(); ++k) {
        const int v = corners[k], vt = pm.cornerVt[k];
        const auto vs = static_cast<std::size_t>(v);
        if (vtOf[vs] < 0) {
          vtOf[vs] = vt;
          mesh.uvs[vs] = pm.vt[static_cast<std::size_t>(vt)];
        } else if (vtOf[vs] != vt &&
                   pm.vt[static_cast<std::size_t>(vtOf[vs])] != pm.vt[static_cast<std::size_t>(vt)]) {
          const auto key = std::make_pair(v, vt);
          auto it = duplicate.find(key);
          if (it == duplicate.end()) {
            if (mesh.vertices.size() >= kMaxVertices) fail(path, "too many vertices after splitting texture seams");
            it = duplicate.emplace(key, static_cast<int>(mesh.vertices.size())).first;
            mesh.vertices.push_back(mesh.vertices[vs]);
            mesh.uvs.push_back(pm.vt[static_cast<std::size_t>(vt)]);
          }
          corners[k] = it->second;
        }
      }
    }
  }

  mesh.faces.reserve(corners.size() - 2 * poly.size());
  for (std::size_t f = 0; f < poly.size(); ++f) {
    const int* c = corners.data() + poly.begin[f];
    for (std::size_t k = 1; k + 1 < poly.corners(f); ++k) mesh.faces.push_back({c[0], c[k], c[k + 1]});
  }
  return mesh;
}

}  // namespace

TriangleMesh loadMesh(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".ply" && ext != ".obj") fail(path, "unsupported file type '" + ext + "' (expected .ply or .obj)");
  try {
    const std::string data = readFile(path);
    const bool obj = ext == ".obj";
    return assemble(path, obj ? parseObj(path, data) : parsePly(path, data), obj);
  } catch (const GeometryError&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, std::string("cannot load the mesh (") + e.what() + ")");
  }
}

}  // namespace sim
}  // namespace tricam
