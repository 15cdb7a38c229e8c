// Loading PCD files into planar arrays (the only unit with PCL's I/O headers) and colouring them.
#include <tricam/view/cloud.h>

#include <tricam/cli/cli.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

namespace tricam::view {

namespace {

std::string fieldList(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : " ") + n;
  return s.empty() ? "none" : s;
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

float readAs(const std::uint8_t* p, std::uint8_t type) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<float>(v);
  };
  switch (type) {
    case pcl::PCLPointField::INT8: return get(std::int8_t{});
    case pcl::PCLPointField::UINT8: return get(std::uint8_t{});
    case pcl::PCLPointField::INT16: return get(std::int16_t{});
    case pcl::PCLPointField::UINT16: return get(std::uint16_t{});
    case pcl::PCLPointField::INT32: return get(std::int32_t{});
    case pcl::PCLPointField::UINT32: return get(std::uint32_t{});
    case pcl::PCLPointField::FLOAT64: return get(double{});
    default: return get(float{});
  }
}

/// One field to extract: where it is in a point, its type, where it goes.
struct Target {
  std::size_t offset;
  std::uint8_t type;
  float* out;
};

/// Checks field `name` (present, scalar, numeric) and sizes `out` for it.
Target target(const pcl::PCLPointCloud2& c, const std::string& path, const std::string& name,
              const std::vector<std::string>& names, std::vector<float>& out) {
  const pcl::PCLPointField* f = findField(c, name);
  if (!f) throw InputError(path + ": no field '" + name + "' (fields: " + fieldList(names) + ")");
  if (f->count != 1) throw InputError(path + ": field '" + name + "' has " + std::to_string(f->count) +
                                      " elements per point; only scalar fields can be drawn");
  if (f->datatype < pcl::PCLPointField::INT8 || f->datatype > pcl::PCLPointField::FLOAT64)
    throw InputError(path + ": field '" + name + "' has an unsupported data type");
  out.resize(static_cast<std::size_t>(c.width) * c.height);
  return {f->offset, f->datatype, out.data()};
}

/// All targets in one pass over the point data (large clouds: one sweep through memory instead of one per field).
void extract(const pcl::PCLPointCloud2& c, const std::vector<Target>& targets) {
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  const std::uint8_t* p = c.data.data();
  for (std::size_t i = 0; i < n; ++i, p += c.point_step)
    for (const Target& t : targets) t.out[i] = readAs(p + t.offset, t.type);
}

void extractColour(const pcl::PCLPointCloud2& c, Cloud& out) {
  const pcl::PCLPointField* f = findField(c, "rgba");
  out.has_alpha = f != nullptr;
  if (!f) f = findField(c, "rgb");
  if (!f || f->count != 1 || pcl::getFieldSize(f->datatype) != 4) return;
  const std::size_t n = out.size();
  out.rgba.resize(n);
  const std::uint8_t* p = c.data.data() + f->offset;
  for (std::size_t i = 0; i < n; ++i, p += c.point_step) std::memcpy(&out.rgba[i], p, 4);
  if (!out.has_alpha)  // an rgb field carries no alpha: every point has a colour
    for (auto& v : out.rgba) v |= 0xff000000u;
}

// A camera bit mask stored as a float; values outside an unsigned mask (damaged files) mean no camera.
unsigned toMask(float v) { return v > 0.0f && v < 4294967296.0f ? static_cast<unsigned>(v) : 0u; }

bool hasColour(const Cloud& c, std::size_t i, const std::vector<float>* source) {
  if (source) return toMask((*source)[i]) > 0;
  return !c.has_alpha || (c.rgba[i] >> 24) != 0;
}

bool finiteXyz(const Cloud& c, std::size_t i) {
  return std::isfinite(c.x[i]) && std::isfinite(c.y[i]) && std::isfinite(c.z[i]);
}

const std::vector<float>* optionalScalar(const Cloud& c, const std::string& name) {
  auto it = c.scalars.find(name);
  return it == c.scalars.end() ? nullptr : &it->second;
}

/// The rgb-mode colour of every point (kNoColour where there is none).
std::vector<Rgb> rgbColours(const Cloud& c) {
  const std::vector<float>* source = optionalScalar(c, "source");
  std::vector<Rgb> out(c.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = hasColour(c, i, source) ? fromPacked(c.rgba[i]) : kNoColour;
  return out;
}

std::string cameraLabel(const ColourContext& ctx, int c) {
  if (c < static_cast<int>(ctx.camera_names.size())) return ctx.camera_names[c];
  if (c < 2) return c == 0 ? "left" : "right";
  return "camera " + std::to_string(c);
}

}  // namespace

bool Cloud::hasField(const std::string& name) const {
  return std::find(field_names.begin(), field_names.end(), name) != field_names.end();
}

const std::vector<float>& Cloud::scalar(const std::string& name) const {
  if (name == "x") return x;
  if (name == "y") return y;
  if (name == "z") return z;
  auto it = scalars.find(name);
  if (it == scalars.end()) throw InputError(path + ": no field '" + name + "' (fields: " + fieldList(field_names) + ")");
  return it->second;
}

std::size_t Cloud::finiteCount() const {
  std::size_t k = 0;
  for (std::size_t i = 0; i < size(); ++i) k += finiteXyz(*this, i);
  return k;
}

namespace {

/// A PCD input must be a readable file (PCL's reader does not return on a directory) whose header and data
/// agree (cli::checkPcdFile).
pcl::PCLPointCloud2 checkPcdPath(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": a directory, neither a PCD file nor a recording (no index.csv)");
  if (!std::ifstream(path)) throw InputError(path + ": cannot open the file");
  try {
    return cli::checkPcdFile(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

}  // namespace

Cloud loadCloud(const std::string& path, const std::vector<std::string>& scalar_fields) {
  checkPcdPath(path);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int rc = -1;
  try {
    rc = reader.read(path, blob);
  } catch (const std::exception&) {  // PCL's parser throws on some malformed lines (std::out_of_range)
    rc = -1;
  }
  if (rc < 0 || blob.fields.empty())
    throw InputError(path + ": cannot read it as a PCD file (bad header, or the point data is truncated)");
  Cloud c;
  c.path = path;
  c.width = blob.width;
  c.height = blob.height;
  for (const auto& f : blob.fields) c.field_names.push_back(f.name);
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw InputError(path + ": the cloud is empty (0 points)");
  if (blob.data.size() < n * blob.point_step) throw InputError(path + ": the point data is truncated");
  for (const char* axis : {"x", "y", "z"})
    if (!findField(blob, axis))
      throw InputError(path + ": no field '" + axis + "' (needs x, y, z; fields: " + fieldList(c.field_names) + ")");
  std::vector<Target> targets = {target(blob, path, "x", c.field_names, c.x),
                                 target(blob, path, "y", c.field_names, c.y),
                                 target(blob, path, "z", c.field_names, c.z)};
  for (const auto& name : scalar_fields) {
    if (name == "x" || name == "y" || name == "z" || c.scalars.count(name)) continue;
    targets.push_back(target(blob, path, name, c.field_names, c.scalars[name]));
  }
  extract(blob, targets);
  extractColour(blob, c);
  return c;
}

void fieldsForMode(const ModeSpec& mode, std::vector<std::string>& required, std::vector<std::string>& optional) {
  required.clear();
  optional.clear();
  switch (mode.mode) {
    case Mode::kRgb: optional = {"source"}; break;
    case Mode::kValidity: required = {"visible", "occluded", "source"}; optional = {"mixed"}; break;
    case Mode::kSource: required = {"source"}; optional = {"visible", "occluded"}; break;
    case Mode::kOverlay: required = {"occluded"}; optional = {"visible", "source"}; break;
    case Mode::kDepth:
    case Mode::kAmplitude:
    case Mode::kField: required = {mode.field}; break;
  }
}

std::vector<std::string> readFieldNames(const std::string& path) {
  std::vector<std::string> names;
  for (const auto& f : checkPcdPath(path).fields) names.push_back(f.name);
  return names;
}

ModeSpec defaultModeFor(const std::string& path) {
  const std::vector<std::string> names = readFieldNames(path);
  const bool colour = std::find(names.begin(), names.end(), "rgba") != names.end() ||
                      std::find(names.begin(), names.end(), "rgb") != names.end();
  return colour ? ModeSpec{Mode::kRgb, ""} : ModeSpec{Mode::kDepth, "z"};
}

Cloud loadCloudForMode(const std::string& path, const ModeSpec& mode) {
  std::vector<std::string> required, optional;
  fieldsForMode(mode, required, optional);
  // Check the header first, so a missing field is reported before a large file is read.
  const std::vector<std::string> names = readFieldNames(path);
  auto has = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  for (const char* axis : {"x", "y", "z"})
    if (!has(axis))
      throw InputError(path + ": no field '" + std::string(axis) + "' (needs x, y, z; fields: " + fieldList(names) + ")");
  for (const auto& r : required)
    if (!has(r))
      throw InputError(path + ": no field '" + r + "' (mode " + toString(mode) + " needs it; fields: " +
                       fieldList(names) + ")");
  if ((mode.mode == Mode::kRgb || mode.mode == Mode::kOverlay) && !has("rgba") && !has("rgb"))
    throw InputError(path + ": no field 'rgb' or 'rgba' (mode " + toString(mode) + " needs a colour; fields: " +
                     fieldList(names) + ")");
  std::vector<std::string> load = required;
  for (const auto& o : optional)
    if (has(o)) load.push_back(o);
  Cloud c = loadCloud(path, load);
  if ((mode.mode == Mode::kRgb || mode.mode == Mode::kOverlay) && c.rgba.empty())
    throw InputError(path + ": the colour field is not a 4-byte scalar");
  if (c.finiteCount() == 0)
    throw InputError(path + ": no point has finite x, y, z (all " + std::to_string(c.size()) + " are NaN or inf)");
  return c;
}

ColourContext makeContext(const std::vector<Cloud>& clouds, const ModeSpec& mode, int rig_cameras,
                          const std::vector<std::string>& camera_names, const double* range) {
  ColourContext ctx;
  ctx.camera_names = camera_names;
  if (rig_cameras > 0) {
    ctx.num_cameras = rig_cameras;
  } else {
    unsigned bits = 0;
    for (const auto& c : clouds)
      for (const char* f : {"visible", "occluded"})
        if (const auto* v = optionalScalar(c, f))
          for (float m : *v) bits |= toMask(m);
    int highest = 0;
    for (int b = 0; b < 8; ++b)
      if ((bits >> b) & 1u) highest = b + 1;
    ctx.num_cameras = std::max(2, highest);
  }
  if (mode.mode != Mode::kDepth && mode.mode != Mode::kAmplitude && mode.mode != Mode::kField) return ctx;
  if (range) {
    ctx.min = range[0];
    ctx.max = range[1];
    return ctx;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& c : clouds) {
    const std::vector<float>& v = c.scalar(mode.field);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (std::isfinite(v[i]) && finiteXyz(c, i)) {
        lo = std::min(lo, static_cast<double>(v[i]));
        hi = std::max(hi, static_cast<double>(v[i]));
      }
  }
  if (lo <= hi) {
    ctx.min = lo;
    ctx.max = hi;
  }
  return ctx;
}

std::vector<Rgb> colourise(const Cloud& c, const ModeSpec& mode, const ColourContext& ctx) {
  const std::size_t n = c.size();
  switch (mode.mode) {
    case Mode::kRgb: return rgbColours(c);
    case Mode::kValidity: {
      const auto &vis = c.scalar("visible"), &occ = c.scalar("occluded"), &src = c.scalar("source");
      const std::vector<float>* mixed = optionalScalar(c, "mixed");  // clouds written before the field: none
      std::vector<Rgb> out(n);
      for (std::size_t i = 0; i < n; ++i)
        out[i] = categoryColour(classify(vis[i], occ[i], src[i], ctx.num_cameras, mixed ? (*mixed)[i] : 0.0f));
      return out;
    }
    case Mode::kSource: {
      const auto& src = c.scalar("source");
      std::vector<Rgb> out(n);
      for (std::size_t i = 0; i < n; ++i) out[i] = sourceColour(toMask(src[i]));
      return out;
    }
    case Mode::kOverlay: {
      std::vector<Rgb> out = rgbColours(c);
      const auto& occ = c.scalar("occluded");
      const Rgb first = categoryColour(Category::kOccludedFirst), other = categoryColour(Category::kOccludedOther);
      for (std::size_t i = 0; i < n; ++i) {
        const unsigned m = toMask(occ[i]);
        if (m & 1u) out[i] = blend(out[i], first, 0.5);
        else if (m) out[i] = blend(out[i], other, 0.5);
      }
      return out;
    }
    case Mode::kDepth:
    case Mode::kAmplitude:
    case Mode::kField: {
      const auto& v = c.scalar(mode.field);
      const double span = ctx.max - ctx.min;
      std::vector<Rgb> out(n);
      for (std::size_t i = 0; i < n; ++i)
        out[i] = std::isfinite(v[i]) ? colormap(span > 0 ? (v[i] - ctx.min) / span : 0.5) : kNoColour;
      return out;
    }
  }
  return std::vector<Rgb>(n, kNoColour);
}

Legend makeLegend(const ModeSpec& mode, const ColourContext& ctx) {
  Legend l;
  switch (mode.mode) {
    case Mode::kRgb: l.entries = {{"no colour", kNoColour}}; break;
    case Mode::kValidity:
      for (int k = 0; k < kCategoryCount; ++k) {
        const auto c = static_cast<Category>(k);
        l.entries.push_back({categoryLabel(c, ctx.camera_names), categoryColour(c)});
      }
      break;
    case Mode::kSource:
      l.entries.push_back({"no colour", kNoColour});
      for (int c = 0; c < ctx.num_cameras; ++c) l.entries.push_back({"from " + cameraLabel(ctx, c), sourceColour(c + 1)});
      break;
    case Mode::kOverlay:
      l.entries = {{"occluded in " + cameraLabel(ctx, 0), categoryColour(Category::kOccludedFirst)},
                   {ctx.num_cameras > 2 ? "occluded in another camera" : "occluded in " + cameraLabel(ctx, 1),
                    categoryColour(Category::kOccludedOther)},
                   {"no colour", kNoColour}};
      break;
    case Mode::kDepth:
    case Mode::kAmplitude:
    case Mode::kField:
      l.bar = true;
      l.bar_label = mode.mode == Mode::kDepth ? "depth z [m]" : mode.field;
      l.min = ctx.min;
      l.max = ctx.max;
      break;
  }
  return l;
}

}  // namespace tricam::view
