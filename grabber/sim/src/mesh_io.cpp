// tricam — virtual rig: PLY / OBJ mesh loading through PCL's readers (the only PCL-facing file of the
// ray-casting core; no PCL type leaks into tricam/sim/raycast.h).
//
// * Geometry and polygons come from pcl::io::loadPLYFile / pcl::io::loadOBJFile into a pcl::PolygonMesh.
// * Polygons are fan-triangulated: (v0, v1, v2), (v0, v2, v3), …
// * Texture coordinates. PLY: PCL keeps unknown vertex properties as fields of the vertex cloud, so uvs are
//   read from the field pairs u/v, s/t, texture_u/texture_v or texture_s/texture_t. OBJ: PCL's
//   PolygonMesh reader drops `vt` and the per-corner texture indices, so the file is scanned a second time
//   for them here. OBJ uvs are per face corner; a vertex used with different uvs is duplicated so that the
//   result has one uv per vertex.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/PolygonMesh.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/ply_io.h>

#include <tricam/sim/raycast.h>

namespace tricam {
namespace sim {
namespace {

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

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& cloud, const char* name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// One scalar of any PCL field type, as float.
float readScalar(const pcl::PCLPointCloud2& cloud, std::size_t point, const pcl::PCLPointField& f) {
  const std::uint8_t* p = cloud.data.data() + point * cloud.point_step + f.offset;
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<float>(v);
  };
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: return get(std::int8_t{});
    case pcl::PCLPointField::UINT8: return get(std::uint8_t{});
    case pcl::PCLPointField::INT16: return get(std::int16_t{});
    case pcl::PCLPointField::UINT16: return get(std::uint16_t{});
    case pcl::PCLPointField::INT32: return get(std::int32_t{});
    case pcl::PCLPointField::UINT32: return get(std::uint32_t{});
    case pcl::PCLPointField::FLOAT32: return get(float{});
    case pcl::PCLPointField::FLOAT64: return get(double{});
    default: return std::numeric_limits<float>::quiet_NaN();
  }
}

/// Texture data of an OBJ file that PCL's PolygonMesh reader ignores: the `vt` list and, per face (in file
/// order, like PCL's polygons), the texture index of each corner (−1 where a corner has none).
struct ObjTexture {
  std::vector<Eigen::Vector2f> vt;
  std::vector<std::vector<int>> cornerVt;
};

ObjTexture scanObjTexture(const std::string& path) {
  ObjTexture tex;
  std::ifstream in(path);
  std::string line, tok;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    ls.imbue(std::locale::classic());
    if (!(ls >> tok)) continue;
    if (tok == "vt") {
      float u = 0.f, v = 0.f;
      ls >> u;
      if (!(ls >> v)) v = 0.f;  // "vt u" is legal (1-D texture)
      tex.vt.emplace_back(u, v);
    } else if (tok == "f") {
      std::vector<int> corners;
      while (ls >> tok) {
        // v, v/vt, v/vt/vn or v//vn
        const auto s1 = tok.find('/');
        int vt = -1;
        if (s1 != std::string::npos) {
          const auto s2 = tok.find('/', s1 + 1);
          const std::string field = tok.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
          if (!field.empty()) {
            const long idx = std::strtol(field.c_str(), nullptr, 10);
            // OBJ indices are 1-based; negative ones count back from the latest vt.
            vt = idx < 0 ? static_cast<int>(tex.vt.size() + idx) : static_cast<int>(idx - 1);
            if (vt < 0 || vt >= static_cast<int>(tex.vt.size())) {
              std::ostringstream os;
              os << "face " << tex.cornerVt.size() << " references texture coordinate " << idx << " but only "
                 << tex.vt.size() << " 'vt' lines precede it";
              fail(path, os.str());
            }
          }
        }
        corners.push_back(vt);
      }
      tex.cornerVt.push_back(std::move(corners));
    }
  }
  return tex;
}

}  // namespace

TriangleMesh loadMesh(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".ply" && ext != ".obj") fail(path, "unsupported file type '" + ext + "' (expected .ply or .obj)");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) fail(path, "cannot open the file (" + std::string(std::strerror(errno)) + ")");
  }
  pcl::PolygonMesh pm;
  const int rc = ext == ".ply" ? pcl::io::loadPLYFile(path, pm) : pcl::io::loadOBJFile(path, pm);
  if (rc < 0) fail(path, "PCL could not parse the file as " + std::string(ext == ".ply" ? "PLY" : "OBJ"));

  const pcl::PCLPointCloud2& cloud = pm.cloud;
  const std::size_t nv = static_cast<std::size_t>(cloud.width) * cloud.height;
  const pcl::PCLPointField* fx = findField(cloud, "x");
  const pcl::PCLPointField* fy = findField(cloud, "y");
  const pcl::PCLPointField* fz = findField(cloud, "z");
  if (nv > 0 && (!fx || !fy || !fz)) fail(path, "the vertices have no x, y, z properties");
  if (nv > 0 && cloud.data.size() < nv * cloud.point_step) fail(path, "truncated vertex data");

  TriangleMesh mesh;
  mesh.vertices.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3f v(readScalar(cloud, i, *fx), readScalar(cloud, i, *fy), readScalar(cloud, i, *fz));
    if (!v.allFinite()) fail(path, "vertex " + std::to_string(i) + " is not finite");
    mesh.vertices[i] = v;
  }

  if (pm.polygons.empty()) fail(path, "the file has no faces");
  for (std::size_t f = 0; f < pm.polygons.size(); ++f) {
    const auto& poly = pm.polygons[f].vertices;
    if (poly.size() < 3)
      fail(path, "face " + std::to_string(f) + " has " + std::to_string(poly.size()) + " vertices (need ≥ 3)");
    for (const auto v : poly) {
      // PCL's indices are unsigned in the file's sense; an OBJ index 0 or a bad PLY index shows up here.
      if (v < 0 || static_cast<std::size_t>(v) >= nv) {
        std::ostringstream os;
        os << "face " << f << " references vertex " << static_cast<long long>(v) << " but the file has " << nv
           << " vertices";
        fail(path, os.str());
      }
    }
  }

  // Per-corner vertex indices (possibly remapped by OBJ uv splitting below), then fan triangulation.
  std::vector<std::vector<int>> corners(pm.polygons.size());
  for (std::size_t f = 0; f < pm.polygons.size(); ++f)
    corners[f].assign(pm.polygons[f].vertices.begin(), pm.polygons[f].vertices.end());

  if (ext == ".ply") {
    static const char* const kUvNames[][2] = {
        {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (const auto& names : kUvNames) {
      const pcl::PCLPointField* fu = findField(cloud, names[0]);
      const pcl::PCLPointField* fv = findField(cloud, names[1]);
      if (!fu || !fv) continue;
      mesh.uvs.resize(nv);
      for (std::size_t i = 0; i < nv; ++i)
        mesh.uvs[i] = Eigen::Vector2f(readScalar(cloud, i, *fu), readScalar(cloud, i, *fv));
      break;
    }
  } else {
    const ObjTexture tex = scanObjTexture(path);
    bool complete = !tex.vt.empty() && tex.cornerVt.size() == corners.size();
    for (std::size_t f = 0; complete && f < corners.size(); ++f) {
      complete = tex.cornerVt[f].size() == corners[f].size() &&
                 std::find(tex.cornerVt[f].begin(), tex.cornerVt[f].end(), -1) == tex.cornerVt[f].end();
    }
    if (complete) {
      // Give each vertex the uv of its first use; a later use with a different uv gets a duplicate vertex.
      std::vector<int> vtOf(nv, -1);
      std::map<std::pair<int, int>, int> duplicate;  // (vertex, vt) → new vertex
      mesh.uvs.assign(nv, Eigen::Vector2f::Zero());
      for (std::size_t f = 0; f < corners.size(); ++f) {
        for (std::size_t k = 0; k < corners[f].size(); ++k) {
          const int v = corners[f][k], vt = tex.cornerVt[f][k];
          if (vtOf[v] < 0) {
            vtOf[v] = vt;
            mesh.uvs[v] = tex.vt[vt];
          } else if (vtOf[v] != vt && tex.vt[vtOf[v]] != tex.vt[vt]) {
            const auto key = std::make_pair(v, vt);
            auto it = duplicate.find(key);
            if (it == duplicate.end()) {
              it = duplicate.emplace(key, static_cast<int>(mesh.vertices.size())).first;
              mesh.vertices.push_back(mesh.vertices[v]);
              mesh.uvs.push_back(tex.vt[vt]);
            }
            corners[f][k] = it->second;
          }
        }
      }
    }
  }

  std::size_t ntri = 0;
  for (const auto& c : corners) ntri += c.size() - 2;
  mesh.faces.reserve(ntri);
  for (const auto& c : corners)
    for (std::size_t k = 1; k + 1 < c.size(); ++k) mesh.faces.push_back({c[0], c[k], c[k + 1]});
  return mesh;
}

}  // namespace sim
}  // namespace tricam
