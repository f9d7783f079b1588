// SPDX-License-Identifier: GPL-3.0-or-later
// PLY and STL files checked before OpenMesh reads them, and OFF files read (docs/architecture.md,
// "Bad input"). OpenMesh trusts what a file says: a PLY without end_header kept it printing forever,
// a list count of 4e9 in a 220-byte file was allocated, and a face naming a vertex that does not
// exist was dropped without a word. Here every count is held to the file's size and every face index
// to the vertex count, in one pass over the bytes, before anything is allocated from them.
#include "mesh_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/volume.h"

namespace serpentine {
namespace {

constexpr std::size_t kMaxHeader = 64 * 1024;  // a PLY header longer than this is not a mesh
constexpr double kMaxCount = 2147483647.0;     // vertex and face indices are ints downstream

// One PLY property: a scalar of `size` bytes, or a list (count of `count_size` bytes, items of `size`).
struct PlyProperty {
  std::string name;
  std::string type, count_type;  // count_type empty: a scalar
  int size = 0, count_size = 0;
};

struct PlyElement {
  std::string name;
  double count = 0;
  std::vector<PlyProperty> properties;
};

// The whole of `word` as a number, NaN when it is not one (a NUL inside a word ended strtod's
// reading as if the word had ended).
double number_of(const std::string& word) {
  char* stop = nullptr;
  const double x = std::strtod(word.c_str(), &stop);
  return !word.empty() && stop == word.c_str() + word.size() ? x : std::nan("");
}

int ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool is_face_index_list(const PlyElement& e, const PlyProperty& p) {
  return e.name == "face" && !p.count_type.empty() &&
         (p.name == "vertex_indices" || p.name == "vertex_index");
}

// Reads one binary value of PLY type `t` as a double.
double binary_value(const char* at, const std::string& t, bool swap) {
  unsigned char b[8];
  const int n = ply_type_size(t);
  std::memcpy(b, at, std::size_t(n));
  if (swap) std::reverse(b, b + n);
  auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof v);
    return double(v);
  };
  if (t == "char" || t == "int8") return as(std::int8_t{});
  if (t == "uchar" || t == "uint8") return as(std::uint8_t{});
  if (t == "short" || t == "int16") return as(std::int16_t{});
  if (t == "ushort" || t == "uint16") return as(std::uint16_t{});
  if (t == "int" || t == "int32") return as(std::int32_t{});
  if (t == "uint" || t == "uint32") return as(std::uint32_t{});
  if (t == "float" || t == "float32") return as(float{});
  return as(double{});
}

class PlyCheck {
 public:
  PlyCheck(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}

  /// @return the triangles the faces make (a polygon of n corners makes n - 2)
  double run() {
    header();
    if (format_ == "ascii")
      ascii();
    else
      binary();
    return triangles_;
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(source_, field, what);
  }

  void header() {
    if (bytes_.compare(0, 4, "ply\n") != 0 && bytes_.compare(0, 5, "ply\r\n") != 0)
      fail("header", "a PLY file expected (first line \"ply\")");
    // A line of its own: OpenMesh looked for it forever when it was not.
    std::size_t end = 0;
    for (std::size_t at = bytes_.find("\nend_header"); at != std::string::npos && at < kMaxHeader;
         at = bytes_.find("\nend_header", at + 1)) {
      const std::size_t after = at + 11;
      if (after == bytes_.size() || bytes_[after] == '\n' || bytes_[after] == '\r') {
        end = at + 1;
        break;
      }
    }
    if (end == 0) fail("header", "a PLY header ending in an end_header line expected (within 64 KiB)");
    const std::size_t data = bytes_.find('\n', end);
    data_ = data == std::string::npos ? bytes_.size() : data + 1;
    // Text, and every line one of the header's own: OpenMesh's parser went astray on anything else
    // (a NUL in an element's name made it allocate without end).
    for (std::size_t i = 0; i < end; ++i) {
      const auto c = static_cast<unsigned char>(bytes_[i]);
      if ((c < 32 && c != '\n' && c != '\r' && c != '\t') || c > 126)
        fail("header", fmt::format("text expected in the PLY header, got byte {} at {}", int(c), i));
    }
    std::istringstream lines(bytes_.substr(0, end));
    std::string line;
    std::getline(lines, line);  // "ply"
    while (std::getline(lines, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream words(line);
      std::string word;
      words >> word;
      std::vector<std::string> rest;
      for (std::string w; words >> w;) rest.push_back(w);
      words.clear();
      words.str(line.substr(line.find(word) + word.size()));
      const std::size_t n = rest.size();
      if (word == "comment" || word == "obj_info" || word.empty()) continue;
      if ((word == "format" && n != 2) || (word == "element" && n != 2) ||
          (word == "property" && n != 2 && !(n == 4 && rest[0] == "list")) ||
          (word != "format" && word != "element" && word != "property"))
        fail("header", "a PLY header line expected (format, element, property, comment), got '" +
                           line.substr(0, 60) + "'");
      if (word == "format") {
        words >> format_;
        if (format_ != "ascii" && format_ != "binary_little_endian" && format_ != "binary_big_endian")
          fail("format", "ascii, binary_little_endian or binary_big_endian expected, got '" + format_ + "'");
        if (rest[1] != "1.0")  // OpenMesh's header reader looped on anything else
          fail("format", "version 1.0 expected, got '" + rest[1].substr(0, 40) + "'");
      } else if (word == "element") {
        PlyElement e;
        std::string count;
        words >> e.name >> count;
        e.count = number_of(count);
        if (!(e.count >= 0) || e.count > kMaxCount || e.count != std::floor(e.count))
          fail("element " + e.name, fmt::format("a whole count from 0 to 2^31-1 expected, got '{}'", count));
        elements_.push_back(e);
      } else if (word == "property") {
        if (elements_.empty()) fail("header", "a property before any element");
        PlyProperty p;
        words >> p.type;
        if (p.type == "list") {
          p.count_type = p.type;
          words >> p.count_type >> p.type;
          p.count_size = ply_type_size(p.count_type);
          if (!p.count_size || p.count_type == "float" || p.count_type == "double" ||
              p.count_type == "float32" || p.count_type == "float64")
            fail("property", "a list count of an integer type expected, got '" + p.count_type + "'");
        }
        words >> p.name;
        p.size = ply_type_size(p.type);
        if (!p.size) fail("property " + p.name, "a PLY scalar type expected, got '" + p.type + "'");
        elements_.back().properties.push_back(p);
      }
    }
    if (format_.empty()) fail("format", "a format line expected in the header");
    // A vertex element with x, y and z: what OpenMesh reads (it looped on headers without one).
    const auto vertex = std::find_if(elements_.begin(), elements_.end(),
                                     [](const PlyElement& e) { return e.name == "vertex"; });
    if (vertex == elements_.end()) fail("header", "an element vertex expected");
    for (const char* axis : {"x", "y", "z"})
      if (std::none_of(vertex->properties.begin(), vertex->properties.end(),
                       [&](const PlyProperty& p) { return p.name == axis && p.count_type.empty(); }))
        fail("element vertex", std::string("a scalar property ") + axis + " expected");
    for (const auto& e : elements_)
      if (e.name == "vertex") vertices_ = e.count;
  }

  void check_index(double index, double face) const {
    if (!(index >= 0 && index < vertices_))
      fail("faces",
           fmt::format("face {}: vertex indices from 0 to {} expected, got {}", face, vertices_ - 1, index));
  }

  void check_list_count(double n, const PlyElement& e, const PlyProperty& p, double row) const {
    // A face needs 3 corners; nothing reasonable has more than a million.
    if (!(n >= 0) || n > 1e6 || (is_face_index_list(e, p) && n < 3))
      fail(e.name + "." + p.name, fmt::format("row {}: a list of {} to 1000000 items expected, got {}", row,
                                              is_face_index_list(e, p) ? 3 : 0, n));
  }

  void binary() {
    const std::uint16_t one = 1;
    unsigned char first = 0;
    std::memcpy(&first, &one, 1);
    const bool swap = (format_ == "binary_big_endian") == (first == 1);  // the file's order is not ours
    std::size_t at = data_;
    const std::size_t size = bytes_.size();
    for (const auto& e : elements_) {
      // The smallest a row can be: every scalar and every list's count.
      std::size_t row_min = 0;
      for (const auto& p : e.properties)
        row_min += p.count_type.empty() ? std::size_t(p.size) : std::size_t(p.count_size);
      if (e.count * double(row_min) > double(size - std::min(at, size)))
        fail("element " + e.name,
             fmt::format("{} rows of at least {} bytes expected, the file has {} bytes left", e.count,
                         row_min, size - std::min(at, size)));
      for (double row = 0; row < e.count; ++row)
        for (const auto& p : e.properties) {
          if (p.count_type.empty()) {
            at += std::size_t(p.size);
            continue;
          }
          if (at + std::size_t(p.count_size) > size) truncated(e);
          const double n = binary_value(bytes_.data() + at, p.count_type, swap);
          at += std::size_t(p.count_size);
          check_list_count(n, e, p, row);
          if (is_face_index_list(e, p)) triangles_ += n - 2;
          if (at + std::size_t(n) * std::size_t(p.size) > size) truncated(e);
          if (is_face_index_list(e, p))
            for (std::size_t k = 0; k < std::size_t(n); ++k)
              check_index(binary_value(bytes_.data() + at + k * std::size_t(p.size), p.type, swap), row);
          at += std::size_t(n) * std::size_t(p.size);
        }
      if (at > size) truncated(e);
    }
  }

  void ascii() {
    std::istringstream in(bytes_.substr(data_));
    for (const auto& e : elements_)
      for (double row = 0; row < e.count; ++row) {
        std::string line;
        do {
          if (!std::getline(in, line)) truncated(e);
        } while (line.find_first_not_of(" \t\r") == std::string::npos);
        std::istringstream words(line);
        for (const auto& p : e.properties) {
          double n = 1;
          if (!p.count_type.empty()) {
            if (!(words >> n)) truncated(e);
            check_list_count(n, e, p, row);
            if (is_face_index_list(e, p)) triangles_ += n - 2;
          }
          for (double k = 0; k < n; ++k) {
            std::string word;
            if (!(words >> word))
              fail(e.name, fmt::format("row {}: fewer numbers than the header's properties", row));
            const double x = number_of(word);
            if (!std::isfinite(x))
              fail(e.name + "." + p.name,
                   fmt::format("row {}: a finite number expected, got '{}'", row, word.substr(0, 40)));
            if (is_face_index_list(e, p)) check_index(x, row);
          }
        }
      }
  }

  [[noreturn]] void truncated(const PlyElement& e) const {
    fail("element " + e.name, fmt::format("{} rows expected; the file ends before", e.count));
  }

  const std::string& bytes_;
  std::string source_, format_;
  std::size_t data_ = 0;
  std::vector<PlyElement> elements_;
  double vertices_ = 0, triangles_ = 0;
};

// OFF: "[ST][C][N]OFF", the counts, a line per vertex "x y z [normal] [colour] [s t]", a line per
// face "k i0 ... ik-1 [colour]". Read here, not by OpenMesh: OpenMesh reads a plain OFF's face line
// on into the next face, so a face colour became a corner count (CGAL's quint_tris.off kept 1 of its
// 20 triangles; a fuzzed file with 4444...46 there made it push 4e9 corners), and it takes '#'
// comments for numbers. Each line is read alone, as CGAL's scanner does.
OffMesh parse_off(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes);
  auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(source, field, what);
  };
  std::string word;
  auto next = [&]() -> bool {  // the next word of the header, comments skipped
    while (in >> word) {
      if (word[0] != '#') return true;
      std::string rest;
      std::getline(in, rest);
    }
    return false;
  };
  bool st = false, colour = false, normals = false;
  const bool header = next() && [&] {
    std::size_t at = 0;
    if (word.compare(at, 2, "ST") == 0) st = true, at += 2;
    if (word.compare(at, 1, "C") == 0) colour = true, at += 1;
    if (word.compare(at, 1, "N") == 0) normals = true, at += 1;
    return word.compare(at, std::string::npos, "OFF") == 0;
  }();
  if (!header) fail("header", "a 3D OFF file expected (first word OFF, COFF, NOFF, STOFF, ...)");
  double counts[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    if (!next()) fail("header", "three counts expected (vertices faces edges)");
    if (i == 0 && word == "BINARY") fail("header", "an ASCII OFF expected (binary OFF is not read)");
    counts[i] = number_of(word);
    if (!(counts[i] >= 0) || counts[i] > kMaxCount || counts[i] != std::floor(counts[i]))
      fail("header",
           fmt::format("three counts (vertices faces edges) expected, each a whole number from 0 to "
                       "2^31-1; the {} is '{}'",
                       std::array{"vertex count", "face count", "edge count"}[std::size_t(i)],
                       word.substr(0, 40)));
  }
  // Every vertex takes at least three numbers and separators.
  if (counts[0] * 6 + counts[1] * 8 > double(bytes.size()))
    fail("header",
         fmt::format("{} vertices and {} faces cannot fit in {} bytes", counts[0], counts[1], bytes.size()));
  std::string line;
  std::getline(in, line);  // the rest of the counts line
  std::vector<std::string> words;
  auto data_line = [&](const char* what, double count, double row) {
    do {
      if (!std::getline(in, line))
        fail(what, fmt::format("{:.0f} expected; the file ends after {:.0f}", count, row));
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
    } while (line.find_first_not_of(" \t\r") == std::string::npos);
    std::istringstream split(line);
    words.clear();
    for (std::string w; split >> w;) words.push_back(w);
  };
  OffMesh out;
  TriangleMesh& m = out.mesh;
  const std::size_t nv = std::size_t(counts[0]);
  m.positions.reserve(nv);
  bool all_coloured = colour;
  for (std::size_t v = 0; v < nv; ++v) {
    data_line("vertices", counts[0], double(v));
    double x[3];
    for (int k = 0; k < 3; ++k)
      if (words.size() <= std::size_t(k) || !std::isfinite(x[k] = number_of(words[std::size_t(k)])))
        fail("vertices", fmt::format("vertex {}: three finite coordinates expected", v));
    m.positions.emplace_back(x[0], x[1], x[2]);
    // What follows the position (and the normal): the colour, then the texture coordinates.
    std::size_t first = normals ? 6 : 3, last = words.size();
    if (st) {
      double uv[2] = {0, 0};
      if (last < first + 2 || !std::isfinite(uv[0] = number_of(words[last - 2])) ||
          !std::isfinite(uv[1] = number_of(words[last - 1])))
        fail("vertices",
             fmt::format("vertex {}: texture coordinates s t expected at the end (an STOFF file)", v));
      m.uvs.emplace_back(uv[0], uv[1]);
      last -= 2;
    }
    if (!all_coloured) continue;
    if (last < first + 3) {  // no colour, or one colour-map index: no vertex colours at all
      all_coloured = false;
      continue;
    }
    // Integers from 0 to 255, or fractions from 0 to 1 when any is written with a point; alpha unused.
    const bool fractions =
        std::any_of(words.begin() + long(first), words.begin() + long(first + 3),
                    [](const std::string& w) { return w.find_first_of(".eE") != std::string::npos; });
    double rgb[3];
    for (int k = 0; k < 3; ++k) {
      rgb[k] = number_of(words[first + std::size_t(k)]) / (fractions ? 1.0 : 255.0);
      if (!(rgb[k] >= 0 && rgb[k] <= 1))
        fail("vertices",
             fmt::format("vertex {}: a colour of three numbers from 0 to 255 (or 0 to 1) expected, "
                         "got '{}'",
                         v, words[first + std::size_t(k)].substr(0, 40)));
    }
    m.colors.push_back(srgb_to_linear(rgb[0], rgb[1], rgb[2]));
  }
  if (!all_coloured) m.colors.clear();
  for (std::size_t f = 0; f < std::size_t(counts[1]); ++f) {
    data_line("faces", counts[1], double(f));
    const double n = words.empty() ? -1 : number_of(words[0]);
    if (!(n >= 3 && n <= 1e6) || n != std::floor(n))
      fail("faces", fmt::format("face {}: a corner count of at least 3 expected", f));
    if (double(words.size()) < n + 1)
      fail("faces",
           fmt::format("face {}: {:.0f} vertex indices expected, the line has {}", f, n, words.size() - 1));
    std::vector<int> corners(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < corners.size(); ++k) {
      const double index = number_of(words[k + 1]);
      if (!(index >= 0 && index < counts[0]) || index != std::floor(index))
        fail("faces",
             fmt::format("face {}: {:.0f} vertex indices from 0 to {:.0f} expected", f, n, counts[0] - 1));
      corners[k] = int(index);
    }
    // A fan, as OpenMesh and CGAL cut a polygon; a triangle with a repeated corner has no area.
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
      const std::array<int, 3> t{corners[0], corners[k], corners[k + 1]};
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
        ++out.degenerate;
      else
        m.triangles.push_back(t);
    }
  }
  return out;
}

// Binary STL: 80 bytes, a count, 50 bytes a triangle; the size must match. ASCII STL ("solid") is
// read by OpenMesh; its coordinates are checked after.
double check_stl(const std::string& bytes, const std::string& source) {
  const bool ascii = bytes.compare(0, 5, "solid") == 0 && bytes.find("facet", 0) != std::string::npos &&
                     bytes.find("facet") < 1024;
  if (ascii) {
    // OpenMesh drops a facet with a NaN, an infinity or 1e400 in it, and reads a truncated file's
    // first facets without a word: every vertex line's numbers finite, and the solid ended.
    std::istringstream lines(bytes);
    std::string line;
    double facets = 0;
    for (std::size_t number = 1; std::getline(lines, line); ++number) {
      std::istringstream words(line);
      std::string word;
      words >> word;
      if (word == "facet") ++facets;
      if (word != "vertex") continue;
      for (int k = 0; k < 3; ++k) {
        std::string x;
        if (!(words >> x) || !std::isfinite(number_of(x)))
          throw InputError(source, "vertices",
                           fmt::format("line {}: three finite coordinates expected", number));
      }
    }
    if (bytes.find("endsolid") == std::string::npos)
      throw InputError(source, "file", "an ASCII STL ending in 'endsolid' expected (the file is cut short)");
    return facets;
  }
  if (bytes.size() < 84)
    throw InputError(source, "header", "an STL file expected (84 bytes or more, or 'solid ...')");
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  const double want = 84.0 + 50.0 * n;
  if (double(bytes.size()) != want)
    throw InputError(source, "triangles",
                     fmt::format("{} triangles need {:.0f} bytes, the file has {}", n, want, bytes.size()));
  for (std::uint32_t t = 0; t < n; ++t)  // a normal, three corners, two bytes: the corners finite
    for (int k = 3; k < 12; ++k) {
      float x = 0;
      std::memcpy(&x, bytes.data() + 84 + 50 * std::size_t(t) + 4 * std::size_t(k), 4);
      if (!std::isfinite(x))
        throw InputError(source, "vertices",
                         fmt::format("triangle {}: finite coordinates expected, got {}", t, x));
    }
  return n;
}

}  // namespace

std::size_t check_openmesh_input(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string bytes = read_file(path);
  double triangles = 0;
  if (has_suffix(path, ".ply"))
    triangles = PlyCheck(bytes, source).run();
  else if (has_suffix(path, ".stl"))
    triangles = check_stl(bytes, source);
  return std::size_t(triangles);
}

OffMesh read_off(const std::filesystem::path& path) { return parse_off(read_file(path), path.string()); }

}  // namespace serpentine
