// tricam — colour histograms, cue distances, the learned-view database and the k-NN classifier.
#include <tricam/recognition/recognition.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

namespace tricam::recognition {

ShapeDescriptor parseShapeDescriptor(const std::string& name) {
  if (name == "vfh") return ShapeDescriptor::kVFH;
  if (name == "cvfh") return ShapeDescriptor::kCVFH;
  if (name == "ourcvfh") return ShapeDescriptor::kOURCVFH;
  if (name == "esf") return ShapeDescriptor::kESF;
  throw std::invalid_argument("unknown shape descriptor '" + name + "': expected one of vfh, cvfh, ourcvfh, esf");
}

const char* toString(ShapeDescriptor d) {
  switch (d) {
    case ShapeDescriptor::kVFH: return "vfh";
    case ShapeDescriptor::kCVFH: return "cvfh";
    case ShapeDescriptor::kOURCVFH: return "ourcvfh";
    case ShapeDescriptor::kESF: return "esf";
  }
  return "?";
}

int descriptorSize(ShapeDescriptor d) { return d == ShapeDescriptor::kESF ? 640 : 308; }

namespace {

/// Bin of an 8-bit RGB colour (HSV with H in [0, 360), S and V in [0, 1]).
int colourBin(std::uint8_t r8, std::uint8_t g8, std::uint8_t b8) {
  const float r = r8 / 255.f, g = g8 / 255.f, b = b8 / 255.f;
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
  const float v = mx, s = mx > 0 ? c / mx : 0.f;
  if (s < kMinSaturation || v < kMinValue)
    return kHueBins * kSatBins + std::min(kGreyBins - 1, static_cast<int>(v * kGreyBins));
  float h;
  if (mx == r)
    h = 60.f * std::fmod((g - b) / c + 6.f, 6.f);
  else if (mx == g)
    h = 60.f * ((b - r) / c + 2.f);
  else
    h = 60.f * ((r - g) / c + 4.f);
  const int hb = std::min(kHueBins - 1, static_cast<int>(h / 360.f * kHueBins));
  const float s01 = (s - kMinSaturation) / (1.f - kMinSaturation);
  const int sb = std::min(kSatBins - 1, static_cast<int>(s01 * kSatBins));
  return hb * kSatBins + sb;
}

template <class Each>
std::vector<float> histogram(Each&& each) {
  std::vector<float> h(kColourBins, 0.f);
  double n = 0;
  each([&](const pcl::PointXYZRGBA& p) {
    if (p.a != 255) return;
    h[colourBin(p.r, p.g, p.b)] += 1.f;
    n += 1;
  });
  if (n > 0)
    for (float& v : h) v = static_cast<float>(v / n);
  return h;
}

float median(std::vector<float> v) {
  if (v.empty()) return 1.f;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<float> colourHistogram(const Cloud& object) {
  return histogram([&](auto&& f) {
    for (const auto& p : object) f(p);
  });
}

std::vector<float> colourHistogram(const Cloud& cloud, const std::vector<int>& indices) {
  return histogram([&](auto&& f) {
    for (int i : indices) f(cloud[i]);
  });
}

float l1Distance(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
  return d;
}

float chiSquareDistance(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const float s = a[i] + b[i];
    if (s > 0) d += (a[i] - b[i]) * (a[i] - b[i]) / s;
  }
  return d;
}

// ---- database

void Database::computeScales() {
  std::vector<float> ds, dc;
  for (std::size_t i = 0; i < views.size(); ++i)
    for (std::size_t j = i + 1; j < views.size(); ++j) {
      ds.push_back(l1Distance(views[i].shape, views[j].shape));
      dc.push_back(chiSquareDistance(views[i].colour, views[j].colour));
    }
  shape_scale = std::max(median(ds), 1e-9f);
  colour_scale = std::max(median(dc), 1e-9f);
}

float Database::distance(const View& a, const View& b, float w) const {
  return (1.f - w) * l1Distance(a.shape, b.shape) / shape_scale + w * chiSquareDistance(a.colour, b.colour) / colour_scale;
}

void Database::save(const std::string& path) const {
  std::ofstream os(path);
  if (!os) throw DatabaseError(path + ": cannot open the database for writing");
  os << "tricam-recognition-db " << kVersion << "\n";
  os << "descriptor " << toString(descriptor) << "\n";
  os << std::setprecision(9);
  os << "shape_scale " << shape_scale << "\ncolour_scale " << colour_scale << "\ncolour_weight " << colour_weight << "\n";
  os << "labels " << labels.size() << "\n";
  for (const auto& l : labels) os << l << "\n";
  const std::size_t ns = views.empty() ? 0 : views[0].shape.size(), nc = views.empty() ? 0 : views[0].colour.size();
  os << "views " << views.size() << " " << ns << " " << nc << "\n";
  for (const View& v : views) {
    os << v.label;
    for (float x : v.shape) os << ' ' << x;
    for (float x : v.colour) os << ' ' << x;
    os << "\n";
  }
  os.flush();
  if (!os) throw DatabaseError(path + ": write failed");
}

Database Database::load(const std::string& path) {
  std::ifstream is(path);
  if (!is) throw DatabaseError(path + ": cannot open the database");
  auto fail = [&](const std::string& what) { return DatabaseError(path + ": " + what); };
  std::string magic, key, name;
  int version = 0;
  if (!(is >> magic) ) throw fail("empty file, not a tricam recognition database");
  if (magic != "tricam-recognition-db") throw fail("not a tricam recognition database (no 'tricam-recognition-db' header)");
  if (!(is >> version) || version != kVersion)
    throw fail("database version " + std::to_string(version) + ", this build reads version " + std::to_string(kVersion));
  Database db;
  auto expect = [&](const char* k) {
    if (!(is >> key) || key != k) throw fail(std::string("expected '") + k + "', found '" + key + "'");
  };
  expect("descriptor");
  is >> name;
  try {
    db.descriptor = parseShapeDescriptor(name);
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
  expect("shape_scale");
  is >> db.shape_scale;
  expect("colour_scale");
  is >> db.colour_scale;
  expect("colour_weight");
  is >> db.colour_weight;
  expect("labels");
  std::size_t nl = 0, nv = 0, ns = 0, nc = 0;
  if (!(is >> nl) || nl > 100000) throw fail("bad label count");
  db.labels.resize(nl);
  for (auto& l : db.labels)
    if (!(is >> l)) throw fail("truncated label list");
  expect("views");
  if (!(is >> nv >> ns >> nc) || nv > 10000000 || ns > 100000 || nc > 100000) throw fail("bad view header");
  if (nv == 0) throw fail("the database has no views");
  if (static_cast<int>(ns) != descriptorSize(db.descriptor) || nc != static_cast<std::size_t>(kColourBins))
    throw fail("descriptor sizes " + std::to_string(ns) + "/" + std::to_string(nc) + " do not match " + name);
  db.views.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    View& v = db.views[i];
    v.shape.resize(ns);
    v.colour.resize(nc);
    if (!(is >> v.label)) throw fail("truncated at view " + std::to_string(i));
    if (v.label < 0 || v.label >= static_cast<int>(nl)) throw fail("view " + std::to_string(i) + " has label " +
                                                                   std::to_string(v.label) + " out of range");
    for (float& x : v.shape)
      if (!(is >> x)) throw fail("truncated at view " + std::to_string(i));
    for (float& x : v.colour)
      if (!(is >> x)) throw fail("truncated at view " + std::to_string(i));
  }
  if (!(db.shape_scale > 0) || !(db.colour_scale > 0) || !(db.colour_weight >= 0 && db.colour_weight <= 1))
    throw fail("bad cue scales or colour weight");
  return db;
}

// ---- classifier

KnnClassifier::KnnClassifier(const Database& db, int k) : db_(db), k_(std::max(1, k)) {
  if (db.views.empty()) throw DatabaseError("k-NN classifier: the database has no views");
}

Classification KnnClassifier::vote(std::vector<std::pair<int, float>>& d) const {
  const std::size_t k = std::min<std::size_t>(k_, d.size());
  std::partial_sort(d.begin(), d.begin() + k, d.end(), [](const auto& a, const auto& b) {
    return a.second < b.second || (a.second == b.second && a.first < b.first);
  });
  Classification c;
  c.neighbours.assign(d.begin(), d.begin() + k);
  std::map<int, std::pair<int, float>> votes;  // label → (votes, nearest distance)
  for (const auto& [view, dist] : c.neighbours) {
    auto& v = votes.try_emplace(db_.views[view].label, 0, dist).first->second;
    ++v.first;
    v.second = std::min(v.second, dist);
  }
  for (const auto& [label, v] : votes)
    if (c.label < 0 || v.first > votes[c.label].first ||
        (v.first == votes[c.label].first && v.second < votes[c.label].second)) {
      c.label = label;
      c.distance = v.second;
    }
  return c;
}

Classification KnnClassifier::classify(const View& q, float w) const {
  const View& v0 = db_.views[0];
  if (q.shape.size() != v0.shape.size() || q.colour.size() != v0.colour.size())
    throw std::invalid_argument("k-NN classifier: the view's descriptor sizes (" + std::to_string(q.shape.size()) + ", " +
                                std::to_string(q.colour.size()) + ") do not match the database's (" +
                                std::to_string(v0.shape.size()) + ", " + std::to_string(v0.colour.size()) + ")");
  std::vector<std::pair<int, float>> d(db_.views.size());
  for (std::size_t i = 0; i < db_.views.size(); ++i) d[i] = {static_cast<int>(i), db_.distance(q, db_.views[i], w)};
  return vote(d);
}

double KnnClassifier::leaveOneOut(float w, int exclude) const {
  const int n = static_cast<int>(db_.views.size());
  int correct = 0;
  std::vector<std::pair<int, float>> d;
  for (int i = 0; i < n; ++i) {
    d.clear();
    for (int j = 0; j < n; ++j) {
      if (db_.views[j].label == db_.views[i].label && std::abs(j - i) <= exclude) continue;
      d.emplace_back(j, db_.distance(db_.views[i], db_.views[j], w));
    }
    if (d.empty()) continue;
    if (vote(d).label == db_.views[i].label) ++correct;
  }
  return n ? static_cast<double>(correct) / n : 0.0;
}

float chooseColourWeight(const Database& db, int k, const std::vector<float>& candidates, int exclude,
                         std::vector<double>* accuracies) {
  const KnnClassifier knn(db, k);
  float best = candidates.empty() ? db.colour_weight : candidates[0];
  double best_acc = -1;
  if (accuracies) accuracies->clear();
  for (float w : candidates) {
    const double acc = knn.leaveOneOut(w, exclude);
    if (accuracies) accuracies->push_back(acc);
    if (acc > best_acc + 1e-12 || (std::abs(acc - best_acc) <= 1e-12 && std::abs(w - 0.5f) < std::abs(best - 0.5f))) {
      best_acc = acc;
      best = w;
    }
  }
  return best;
}

}  // namespace tricam::recognition
