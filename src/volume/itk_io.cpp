// SPDX-License-Identifier: GPL-3.0-or-later
// NRRD, NIfTI, MetaImage and DICOM series through ITK's ImageIO classes, used directly (no templated
// image pipeline): the header is read first, checked, and only then the data.
#include <fmt/format.h>
#include <gdcmTrace.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImageIOBase.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <itkVersion.h>
#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "readers.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/memory.h"

namespace serpentine::detail {
namespace {

using IOComponent = itk::CommonEnums::IOComponent;

itk::ImageIOBase::Pointer io_for(const std::filesystem::path& path) {
  if (has_suffix(path, ".nrrd") || has_suffix(path, ".nhdr")) return itk::NrrdImageIO::New().GetPointer();
  if (has_suffix(path, ".nii") || has_suffix(path, ".nii.gz")) return itk::NiftiImageIO::New().GetPointer();
  if (has_suffix(path, ".mha") || has_suffix(path, ".mhd")) return itk::MetaImageIO::New().GetPointer();
  return nullptr;
}

// ITK writes files, not memory: its writers write into a private directory, removed on every path
// out, and the bytes are read back. An interrupt waits until the directory is gone.
class ScratchDir {
 public:
  explicit ScratchDir(const void* owner)
      : path_(std::filesystem::temp_directory_path() /
              fmt::format("serpentine-{}-{}", ::getpid(), reinterpret_cast<std::uintptr_t>(owner))) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  const NoInterrupt no_interrupt_;  // first: it ends after the destructor has removed the directory
  std::filesystem::path path_;
};

ScalarType scalar_type(IOComponent c, const std::string& source) {
  switch (c) {
    case IOComponent::UCHAR:
      return ScalarType::u8;
    case IOComponent::CHAR:
      return ScalarType::i8;
    case IOComponent::USHORT:
      return ScalarType::u16;
    case IOComponent::SHORT:
      return ScalarType::i16;
    case IOComponent::UINT:
      return ScalarType::u32;
    case IOComponent::INT:
      return ScalarType::i32;
    case IOComponent::FLOAT:
      return ScalarType::f32;
    case IOComponent::DOUBLE:
      return ScalarType::f64;
    case IOComponent::ULONG:
    case IOComponent::LONG:
    case IOComponent::ULONGLONG:
    case IOComponent::LONGLONG:
      // 64-bit integers: only labels use them, and label ids that large are not supported.
      throw InputError(source, "type",
                       "a scalar type of 8 to 32 bits or float expected, got 64-bit integers");
    default:
      throw InputError(source, "type",
                       std::string("a scalar type of 8 to 32 bits or float expected, got ") +
                           itk::ImageIOBase::GetComponentTypeAsString(c));
  }
}

IOComponent component_of(ScalarType type) {
  switch (type) {
    case ScalarType::u8:
      return IOComponent::UCHAR;
    case ScalarType::i8:
      return IOComponent::CHAR;
    case ScalarType::u16:
      return IOComponent::USHORT;
    case ScalarType::i16:
      return IOComponent::SHORT;
    case ScalarType::u32:
      return IOComponent::UINT;
    case ScalarType::i32:
      return IOComponent::INT;
    case ScalarType::f32:
      return IOComponent::FLOAT;
    case ScalarType::f64:
      return IOComponent::DOUBLE;
  }
  return IOComponent::FLOAT;
}

// The one-line reason an ITK exception gives, without its file/line preamble.
std::string itk_reason(const itk::ExceptionObject& e) {
  std::string text = e.GetDescription();
  // "itk::ERROR: NrrdImageIO(0x55e8...): " (or "ITK ERROR: ...") says nothing a user needs.
  if (text.rfind("itk::ERROR: ", 0) == 0 || text.rfind("ITK ERROR: ", 0) == 0) {
    const auto end = text.find("): ");
    if (end != std::string::npos) text = text.substr(end + 3);
  }
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "unreadable" : text;
}

// Geometry and type from an IO whose information has been read.
std::pair<VolumeGeometry, ScalarType> header_of(itk::ImageIOBase& io, const std::string& source) {
  const unsigned n = io.GetNumberOfDimensions();
  if (n < 2 || n > 3)
    throw InputError(source, "dimension", fmt::format("a 2D or 3D image expected, got {}D", n));
  if (io.GetNumberOfComponents() != 1)
    throw InputError(
        source, "type",
        fmt::format("a scalar image expected, got {} components per voxel", io.GetNumberOfComponents()));
  VolumeGeometry g;
  for (unsigned a = 0; a < 3; ++a) {
    if (a < n) {
      const auto d = io.GetDimensions(a);
      if (d == 0 || d > static_cast<itk::SizeValueType>(1) << 30)
        throw InputError(source, fmt::format("dims[{}]", a),
                         fmt::format("1 to 2^30 voxels expected, got {}", d));
      g.dims[a] = static_cast<int>(d);
      g.spacing[a] = io.GetSpacing(a);
      g.origin[a] = io.GetOrigin(a);
      const std::vector<double> dir = io.GetDirection(a);
      for (unsigned r = 0; r < 3; ++r) g.direction(r, a) = r < dir.size() ? dir[r] : (r == a ? 1.0 : 0.0);
    } else {
      g.dims[a] = 1;
    }
  }
  const ScalarType type = scalar_type(io.GetComponentType(), source);
  check_geometry(g, type, source);
  return {g, type};
}

// MetaIO, NIfTI's C library and GDCM print their own complaints straight to stderr ("Uncompress
// failed", "DimSize required and not defined.", GDCM's reader errors); while ITK reads, the
// process's stderr goes to /dev/null, so the user sees our one line. (Our own log lines are not
// written meanwhile: ITK's calls are not interleaved with them.)
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null >= 0) ::dup2(null, 2), ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) ::dup2(saved_, 2), ::close(saved_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

// ITK and GDCM print warnings on stderr (missing optional DICOM tags, "No Series were found"); the
// user gets our one-line errors instead.
void quiet_libraries() {
  static const bool once = [] {
    itk::Object::GlobalWarningDisplayOff();
    gdcm::Trace::WarningOff();
    gdcm::Trace::DebugOff();
    return true;
  }();
  (void)once;
}

// Where a NRRD or MetaImage header keeps its data: in the header's own file after byte `offset`, or
// in detached files, raw or compressed. Read from the header by us, before ITK follows it.
struct DataLayout {
  std::vector<std::filesystem::path> files;  ///< detached data files (empty: in the header's file)
  double offset = 0;                         ///< where attached data starts
  bool compressed = false;                   ///< gzip (NRRD), CompressedData (MetaImage)
  double compressed_size = -1;               ///< MetaImage's CompressedDataSize, when given
  bool raw = true;                           ///< stored as bytes (not NRRD ascii or hex)
  double byte_skip = 0;                      ///< NRRD's bytes before the data (-1: the data ends the file)
};

// The geometry lines of a NRRD or MetaImage header, read by us before ITK: ITK turns a NaN spacing
// into 1 without a word, and its MetaImage reader looped on an NDims of 2000000000 or -1. Every
// number finite and within 1e12 (NRRD's "none" and "nan" spacing placeholders aside), NDims and
// dimension 1 to 4.
void check_header_numbers(const std::string& line, bool nrrd, const std::string& source) {
  static const char* const nrrd_keys[] = {"space directions", "spacings",    "space origin", "sizes",
                                          "dimension",        "thicknesses", "axis mins",    "axis maxs"};
  static const char* const meta_keys[] = {"NDims",    "DimSize",    "ElementSpacing", "ElementSize",
                                          "Offset",   "Origin",     "Position",       "TransformMatrix",
                                          "Rotation", "Orientation"};
  const char sep = nrrd ? ':' : '=';
  const auto at = line.find(sep);
  if (at == std::string::npos) return;
  std::string key = line.substr(0, at);
  while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
  bool known = false;
  for (const char* k : nrrd ? std::vector<const char*>(std::begin(nrrd_keys), std::end(nrrd_keys))
                            : std::vector<const char*>(std::begin(meta_keys), std::end(meta_keys)))
    known = known || key == k;
  if (!known) return;
  std::string value = line.substr(at + 1);
  for (char& c : value)
    if (c == '(' || c == ')' || c == ',') c = ' ';
  std::istringstream words(value);
  int count = 0;
  for (std::string word; words >> word; ++count) {
    if (nrrd && (word == "none" || (word == "nan" && key != "spacings" && key != "space directions")))
      continue;
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (*end != '\0' || !std::isfinite(x) || std::abs(x) > 1e12)
      throw InputError(source, key,
                       fmt::format("finite numbers within 1e12 expected, got '{}'", word.substr(0, 40)));
    if ((key == "NDims" || key == "dimension") && !(x >= 1 && x <= 4))
      throw InputError(source, key, fmt::format("1 to 4 dimensions expected, got {}", word));
    if ((key == "DimSize" || key == "sizes") && !(x >= 1 && x == std::floor(x)))
      throw InputError(source, key, fmt::format("whole sizes of at least 1 expected, got {}", word));
  }
  if (count == 0) throw InputError(source, key, "numbers expected");
}

// The bytes a zlib or gzip stream at `offset` of `file` inflates to, counted up to `limit`, or -1
// when it is corrupt: ITK's MetaImage reader printed "Uncompress failed" and went on with zeros.
double inflated_size(const std::filesystem::path& file, double offset, double limit) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(std::streamoff(offset));
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) return -1;  // 15 + 32: zlib or gzip, told by the header
  std::vector<unsigned char> input(1 << 16), output(1 << 18);
  double total = 0;
  int status = Z_OK;
  while (status != Z_STREAM_END && total < limit) {
    if (z.avail_in == 0) {
      in.read(reinterpret_cast<char*>(input.data()), std::streamsize(input.size()));
      z.avail_in = unsigned(in.gcount());
      z.next_in = input.data();
      if (z.avail_in == 0) break;  // the file ends before the stream
    }
    z.avail_out = unsigned(output.size());
    z.next_out = output.data();
    status = inflate(&z, Z_NO_FLUSH);
    if (status != Z_OK && status != Z_STREAM_END && status != Z_BUF_ERROR) {
      inflateEnd(&z);
      return -1;
    }
    total += double(output.size() - z.avail_out);
  }
  inflateEnd(&z);
  return total;
}

// The data files are checked as they are found: a regular file beside the header or in a folder
// below it. A header that names "../../etc/passwd" or an absolute path was read as voxels, with exit
// code 0.
DataLayout data_layout(const std::filesystem::path& header) {
  DataLayout layout;
  const bool nrrd = has_suffix(header, ".nhdr") || has_suffix(header, ".nrrd");
  const bool meta = has_suffix(header, ".mhd") || has_suffix(header, ".mha");
  if (!nrrd && !meta) {
    layout.raw = false;  // NIfTI: its own header says (NiftiHeader)
    return layout;
  }
  std::ifstream in(header, std::ios::binary);
  std::vector<std::string> names;
  bool list = false, done = false, patterned = false;
  for (std::string line; !done && std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (list) {  // NRRD "data file: LIST": one file a line to the end
      if (!line.empty()) names.push_back(line);
      continue;
    }
    auto value_after = [&](char sep) {
      std::string value = line.substr(line.find(sep) + 1);
      value.erase(0, value.find_first_not_of(" \t"));
      while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.pop_back();
      return value;
    };
    check_header_numbers(line, nrrd, header.string());
    if (nrrd && line.rfind("encoding:", 0) == 0) {
      const std::string e = value_after(':');
      // ITK's NrrdIO has no bzip2 ("not available in NrrdIO"), and its error path leaks.
      if (e == "bzip2" || e == "bz2")
        throw InputError(header.string(), "encoding",
                         "raw, gzip or ascii expected: ITK's NRRD reader cannot decode bzip2 (re-save the "
                         "volume with gzip)");
      layout.compressed = e == "gzip" || e == "gz";
      layout.raw = e == "raw" || layout.compressed;
      continue;
    }
    if (nrrd && (line.rfind("byte skip:", 0) == 0 || line.rfind("byteskip:", 0) == 0)) {
      const std::string v = value_after(':');
      char* stop = nullptr;
      const double skip = std::strtod(v.c_str(), &stop);
      if (v.empty() || stop != v.c_str() + v.size() || !(skip >= -1 && skip <= 1e15) ||
          skip != std::floor(skip))
        throw InputError(header.string(), "byte skip",
                         fmt::format("a whole number of bytes from -1 expected, got '{}'", v.substr(0, 40)));
      layout.byte_skip = skip;
      continue;
    }
    auto key_is = [&](const char* key) {  // MetaImage "Key = value", the key whole
      const auto eq = line.find('=');
      if (eq == std::string::npos) return false;
      std::string k = line.substr(0, eq);
      while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
      return k == key;
    };
    if (meta && key_is("CompressedDataSize")) {
      layout.compressed_size = std::strtod(value_after('=').c_str(), nullptr);
      continue;
    }
    if (meta && key_is("CompressedData")) {
      const std::string v = value_after('=');
      layout.compressed = v == "True" || v == "true" || v == "1";
      continue;
    }
    std::string value;
    if (nrrd && (line.rfind("data file:", 0) == 0 || line.rfind("datafile:", 0) == 0))
      value = value_after(':');
    else if (meta && key_is("ElementDataFile"))
      value = value_after('='), done = true;  // MetaImage's last header line
    else if (nrrd && line.empty())
      done = true;  // the end of a NRRD header
    else
      continue;
    const std::string first = value.substr(0, value.find_first_of(" \t"));
    if (first == "LIST") {
      list = true, done = false;
    } else if (first == "LOCAL" && meta) {
      names.clear();
    } else if (!first.empty()) {
      names.push_back(first);
      patterned = patterned || first.find('%') != std::string::npos || value.find(' ') != std::string::npos;
    }
  }
  if (done && names.empty()) layout.offset = double(in.tellg());  // attached data follows the header
  for (const std::string& name : names) {
    const std::filesystem::path file = detached_file(header, name, "data file");
    if (!patterned) {
      check_input_file(file);
      layout.files.push_back(file);
    }
  }
  if (patterned) layout.files.clear(), layout.raw = false;  // a file pattern: ITK resolves and checks it
  return layout;
}

// Data at least as long as the header says, checked before anything is allocated: a 100-byte NRRD
// claiming 1500×1500×1000 floats allocated 8.4 GiB before saying "truncated", and truncated NIfTI
// data read as zeros. Compressed data is bounded by deflate's largest ratio (1032:1), or counted
// when it is a whole gzip file.
void check_data_length(const std::filesystem::path& path, const DataLayout& layout, double needed,
                       const std::string& source) {
  namespace fs = std::filesystem;
  if (!layout.raw || needed <= 0) return;
  // NRRD's byte skip: bytes before the voxels in each data file or, for compressed data, once
  // inflated.
  const double skip = std::max(layout.byte_skip, 0.0) * double(std::max<std::size_t>(1, layout.files.size()));
  if (layout.compressed) needed += skip;
  double have = 0;
  std::string where = "the file";
  if (layout.files.empty()) {
    have = double(fs::file_size(path)) - layout.offset;
  } else {
    for (const auto& f : layout.files) have += double(fs::file_size(f));
    where = layout.files.size() == 1 ? layout.files.front().filename().string() : "its data files";
  }
  if (layout.compressed) {
    if (layout.compressed_size >= 0 && layout.compressed_size != have)
      throw InputError(source, "CompressedDataSize",
                       fmt::format("the compressed data's size, {:.0f} bytes, expected, got {:.0f}", have,
                                   layout.compressed_size));
    if (needed > 1032.0 * std::max(have, 0.0) + 4096)
      throw InputError(
          source, "data",
          fmt::format("{} bytes of compressed data cannot hold the {:.0f} bytes the header describes",
                      std::max(have, 0.0), needed));
    if (layout.files.size() <= 1) {  // one zlib or gzip stream: inflated to count it
      const double got = layout.files.empty() ? inflated_size(path, layout.offset, needed)
                                              : inflated_size(layout.files.front(), 0, needed);
      if (got < 0) throw InputError(source, "data", "corrupt compressed data (zlib could not inflate it)");
      if (got < needed)
        throw InputError(
            source, "data",
            fmt::format("truncated: the header describes {:.0f} bytes of voxels, the compressed data "
                        "holds {:.0f}",
                        needed, got));
    }
    return;
  }
  if (have - skip < needed)
    throw InputError(source, "data",
                     fmt::format("truncated: the header describes {:.0f} bytes of voxels{}, {} holds {:.0f}",
                                 needed, skip > 0 ? fmt::format(" after a byte skip of {:.0f}", skip) : "",
                                 where, std::max(have, 0.0)));
}

// NIfTI-1 and NIfTI-2 headers, checked before ITK reads them: ITK hands a NaN in the sform or the
// quaternion to VNL, which calls abort(), and reads data that is not there as zeros. The fields are
// at the offsets of nifti1.h and nifti2.h; either byte order.
class NiftiHeader {
 public:
  NiftiHeader(const std::filesystem::path& path, const std::string& source) : source_(source) {
    bytes_ = read_start(path, 540);
    if (bytes_.size() >= 4) {
      const std::int32_t size = get<std::int32_t>(0);
      if (size == 348 || size == 540) {
        v2_ = size == 540;
      } else {
        swap_ = true;
        const std::int32_t swapped = get<std::int32_t>(0);
        if (swapped != 348 && swapped != 540) return;  // not NIfTI: ITK says so
        v2_ = swapped == 540;
      }
      valid_ = bytes_.size() >= (v2_ ? 540u : 348u);
      if (!valid_)
        throw InputError(source_, "header", "a complete NIfTI header expected (the file is shorter)");
    }
  }

  /// 16 (float32), 64 (float64), ...: nifti1.h's datatype code; 0 when not NIfTI.
  int datatype() const { return valid_ ? int(v2_ ? get<std::int16_t>(12) : get<std::int16_t>(70)) : 0; }
  /// Whether the file's byte order is not this machine's.
  bool swapped() const { return swap_; }

  // Finite spacing, quaternion, offsets and sform; a rotation quaternion; an invertible sform; a
  // data offset inside the file. Returns the offset and the data's size in bytes.
  std::pair<double, double> check() const {
    if (!valid_) return {0, 0};
    const int ndim = int(v2_ ? get<std::int64_t>(16) : get<std::int16_t>(40));
    if (ndim < 1 || ndim > 7)
      throw InputError(source_, "dim[0]", fmt::format("1 to 7 dimensions expected, got {}", ndim));
    double voxels = 1;
    for (int i = 1; i <= ndim; ++i) {
      const double d = v2_ ? double(get<std::int64_t>(16 + 8 * i)) : double(get<std::int16_t>(40 + 2 * i));
      if (d < 1)
        throw InputError(source_, fmt::format("dim[{}]", i),
                         fmt::format("at least 1 voxel expected, got {}", d));
      voxels *= d;
    }
    const int bitpix = v2_ ? get<std::int16_t>(14) : get<std::int16_t>(72);
    for (int i = 1; i <= std::min(ndim, 3); ++i) {  // ITK took a zero spacing as 1
      const double d = finite(real(v2_ ? 104 + 8 * i : 76 + 4 * i), fmt::format("pixdim[{}]", i));
      if (!(std::abs(d) > 0 && std::abs(d) <= 1e6))
        throw InputError(source_, fmt::format("pixdim[{}]", i),
                         fmt::format("a voxel size in (0, 1e6] expected, got {}", d));
    }
    finite(real(v2_ ? 176 : 112), "scl_slope");
    finite(real(v2_ ? 184 : 116), "scl_inter");
    const int qform = v2_ ? get<std::int32_t>(344) : get<std::int16_t>(252);
    const int sform = v2_ ? get<std::int32_t>(348) : get<std::int16_t>(254);
    if (qform > 0) {
      double norm = 0;
      for (int i = 0; i < 3; ++i) {
        const double q =
            finite(real(v2_ ? 352 + 8 * i : 256 + 4 * i), "quatern_" + std::string(1, char('b' + i)));
        norm += q * q;
      }
      if (norm > 1 + 1e-6)
        throw InputError(source_, "quatern_b",
                         fmt::format("a rotation quaternion (b²+c²+d² ≤ 1) expected, got {:.6g}", norm));
      for (int i = 0; i < 3; ++i)
        finite(real(v2_ ? 376 + 8 * i : 268 + 4 * i), "qoffset_" + std::string(1, char('x' + i)));
    }
    if (sform > 0) {
      Eigen::Matrix3d m;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
          const double x = finite(real(v2_ ? 400 + 32 * r + 8 * c : 280 + 16 * r + 4 * c),
                                  fmt::format("srow_{}[{}]", char('x' + r), c));
          if (c < 3) m(r, c) = x;
        }
      if (!(std::abs(m.determinant()) > 1e-12))
        throw InputError(source_, "srow_x", "an invertible sform (srow_x, srow_y, srow_z) expected");
    }
    const double offset = v2_ ? double(get<std::int64_t>(168)) : finite(real(108), "vox_offset");
    if (offset < (v2_ ? 540 : 348))
      throw InputError(source_, "vox_offset",
                       fmt::format("an offset past the header expected, got {}", offset));
    return {offset, voxels * std::max(bitpix, 8) / 8};
  }

 private:
  template <typename T>
  T get(std::size_t at) const {
    T v;
    std::memcpy(&v, bytes_.data() + at, sizeof v);
    if (swap_) {
      auto* b = reinterpret_cast<unsigned char*>(&v);
      std::reverse(b, b + sizeof v);
    }
    return v;
  }
  double real(std::size_t at) const { return v2_ ? get<double>(at) : double(get<float>(at)); }
  double finite(double x, const std::string& field) const {  // within 1e12: ITK hung on 3e38
    if (!std::isfinite(x) || std::abs(x) > 1e12)
      throw InputError(source_, field, fmt::format("a finite number within 1e12 expected, got {}", x));
    return x;
  }

  std::string source_, bytes_;
  bool valid_ = false, v2_ = false, swap_ = false;
};

}  // namespace

std::string itk_version() { return std::string("ITK ") + itk::Version::GetITKVersion(); }

Volume read_itk(const std::filesystem::path& path) {
  quiet_libraries();
  const std::string source = path.string();
  auto io = io_for(path);
  if (!io) throw InputError(source, "format", "a .nrrd, .nhdr, .nii, .nii.gz, .mha or .mhd file expected");
  check_input_file(path);
  const DataLayout layout = data_layout(path);
  std::pair<double, double> nifti{0, 0};  // data offset and size, when NIfTI
  if (has_suffix(path, ".nii") || has_suffix(path, ".nii.gz")) {
    nifti = NiftiHeader(path, source).check();
    const double end = nifti.first + nifti.second;
    if (nifti.second > 0 && stream_size(path, end) < end)
      throw InputError(
          source, "data",
          fmt::format("truncated: the header describes {:.0f} bytes of voxels from byte {:.0f}, the "
                      "file ends before",
                      nifti.second, nifti.first));
    // ITK reads a NaN in NIfTI float data as 0; the other formats' NaN is refused (to_float).
    const NiftiHeader header(path, source);
    const int datatype = header.datatype();
    if ((datatype == 16 || datatype == 64) && nifti.second > 0 && !header.swapped()) {
      require_memory(end, "the NIfTI data's check", source, "data");
      const std::string all = read_start(path, std::size_t(end));
      to_float(all.data() + std::size_t(nifti.first), datatype == 16 ? ScalarType::f32 : ScalarType::f64,
               std::size_t(nifti.second) / (datatype == 16 ? 4 : 8), source);
    }
  }
  try {
    if (!io->CanReadFile(source.c_str()))
      throw InputError(source, "header", std::string("not a readable ") + io->GetNameOfClass() + " file");
    io->SetFileName(source);
    try {
      const QuietStderr quiet;
      io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
      throw InputError(source, "header", itk_reason(e));
    }
    auto [geometry, type] = header_of(*io, source);
    check_data_length(path, layout, double(geometry.voxel_count()) * double(scalar_size(type)), source);
    itk::ImageIORegion region(io->GetNumberOfDimensions());
    for (unsigned a = 0; a < io->GetNumberOfDimensions(); ++a) {
      region.SetIndex(a, 0);
      region.SetSize(a, geometry.dims[a]);
    }
    io->SetIORegion(region);
    std::vector<char> buffer(geometry.voxel_count() * scalar_size(type));
    {
      const QuietStderr quiet;
      io->Read(buffer.data());
    }
    Volume v;
    v.geometry = geometry;
    v.type = type;
    v.values = to_float(buffer.data(), type, geometry.voxel_count(), source);
    return v;
  } catch (const itk::ExceptionObject& e) {
    throw InputError(source, "data", itk_reason(e));
  }
}

Volume read_dicom_series(const std::filesystem::path& dir) {
  quiet_libraries();
  const std::string source = dir.string();
  // Every file is a DICOM file (the "DICM" preamble at byte 128) before GDCM scans them: GDCM
  // asserted (abort) on files that are not (`volume info /etc`).
  std::size_t slices = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind('.', 0) == 0) continue;  // hidden files
    check_input_file(entry.path(), true);
    if (entry.is_directory()) continue;
    const std::string head = read_start(entry.path(), 132);
    if (head.size() < 132 || head.compare(128, 4, "DICM") != 0)
      throw InputError(
          entry.path().string(), "file",
          "a DICOM file expected (no \"DICM\" at byte 128); a series directory holds its slices only");
    ++slices;
  }
  if (slices == 0) throw InputError(source, "directory", "a directory holding a DICOM series expected");
  try {
    auto names = itk::GDCMSeriesFileNames::New();
    names->SetUseSeriesDetails(true);
    std::optional<QuietStderr> quiet(std::in_place);
    names->SetDirectory(source);
    const auto& uids = names->GetSeriesUIDs();
    quiet.reset();
    if (uids.empty()) throw InputError(source, "directory", "a directory holding a DICOM series expected");
    if (uids.size() > 1)
      throw InputError(
          source, "directory",
          fmt::format("one DICOM series expected, found {}; give a directory with one", uids.size()));
    const std::vector<std::string> files = names->GetFileNames(uids.front());
    // Slices are ordered by position along the normal; each is read with its own IO.
    auto first = itk::GDCMImageIO::New();
    first->SetFileName(files.front());
    first->ReadImageInformation();
    auto [geometry, type] = header_of(*first, files.front());
    if (files.size() > 1) {
      auto last = itk::GDCMImageIO::New();
      last->SetFileName(files.back());
      last->ReadImageInformation();
      Vec3 o1;
      for (int a = 0; a < 3; ++a) o1[a] = last->GetOrigin(a);
      const Vec3 step = (o1 - geometry.origin) / static_cast<double>(files.size() - 1);
      geometry.dims[2] = static_cast<int>(files.size());
      geometry.spacing[2] = step.norm();
      if (geometry.spacing[2] <= 0)
        throw InputError(source, "ImagePositionPatient", "distinct slice positions expected");
      geometry.direction.col(2) = step.normalized();
    }
    // Rescaled DICOM values may be fractional or exceed the stored type: keep them as float.
    const bool rescaled = first->GetRescaleSlope() != 1.0 || first->GetRescaleIntercept() != 0.0;
    if (rescaled) type = ScalarType::f32;
    check_geometry(geometry, type, source);
    Volume v;
    v.geometry = geometry;
    v.type = type;
    v.values.reserve(geometry.voxel_count());
    const std::size_t slice = static_cast<std::size_t>(geometry.dims[0]) * geometry.dims[1];
    for (const auto& file : files) {
      auto io = itk::GDCMImageIO::New();
      io->SetFileName(file);
      io->ReadImageInformation();
      if (io->GetDimensions(0) != static_cast<unsigned>(geometry.dims[0]) ||
          io->GetDimensions(1) != static_cast<unsigned>(geometry.dims[1]))
        throw InputError(file, "dims", "every slice of the series the same size expected");
      itk::ImageIORegion region(2);
      region.SetSize(0, geometry.dims[0]);
      region.SetSize(1, geometry.dims[1]);
      io->SetIORegion(region);
      const ScalarType stored = scalar_type(io->GetComponentType(), file);
      std::vector<char> buffer(slice * scalar_size(stored));
      io->Read(buffer.data());
      const auto values = to_float(buffer.data(), stored, slice, file);
      v.values.insert(v.values.end(), values.begin(), values.end());
    }
    return v;
  } catch (const itk::ExceptionObject& e) {
    throw InputError(source, "DICOM", itk_reason(e));
  }
}

std::vector<std::pair<std::filesystem::path, std::string>> encode_dicom_series(
    const Volume& volume, const std::filesystem::path& dir) {
  quiet_libraries();
  if (volume.type != ScalarType::u8 && volume.type != ScalarType::i8 && volume.type != ScalarType::u16 &&
      volume.type != ScalarType::i16)
    throw InputError(
        "command line", "--output",
        std::string("DICOM holds 8- and 16-bit integers; this volume is ") + scalar_type_name(volume.type));
  const auto& g = volume.geometry;
  const ScratchDir tmp(&volume);
  // One study and one series for every slice, so readers see one series.
  const std::string root = "1.2.826.0.1.3680043.10.1274";
  const std::string study = fmt::format("{}.1.{}", root, ::getpid()), series = study + ".1";
  std::vector<std::pair<std::filesystem::path, std::string>> out;
  const std::size_t slice = static_cast<std::size_t>(g.dims[0]) * g.dims[1];
  try {
    for (int k = 0; k < g.dims[2]; ++k) {
      auto io = itk::GDCMImageIO::New();
      itk::MetaDataDictionary dict;
      itk::EncapsulateMetaData<std::string>(dict, "0020|000d", study);
      itk::EncapsulateMetaData<std::string>(dict, "0020|000e", series);
      itk::EncapsulateMetaData<std::string>(dict, "0020|0013", std::to_string(k + 1));
      // CT Image Storage, not Secondary Capture: GDCM ignores the image plane of secondary captures.
      itk::EncapsulateMetaData<std::string>(dict, "0008|0016", "1.2.840.10008.5.1.4.1.1.2");
      itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "CT");
      // The placement, as DICOM states it: position of the first voxel, row and column directions,
      // pixel spacing (row spacing first, so j then i).
      const Vec3 origin = g.index_to_world(Vec3(0, 0, k));
      itk::EncapsulateMetaData<std::string>(
          dict, "0020|0032", fmt::format("{:.9g}\\{:.9g}\\{:.9g}", origin.x(), origin.y(), origin.z()));
      itk::EncapsulateMetaData<std::string>(
          dict, "0020|0037",
          fmt::format("{:.9g}\\{:.9g}\\{:.9g}\\{:.9g}\\{:.9g}\\{:.9g}", g.direction(0, 0), g.direction(1, 0),
                      g.direction(2, 0), g.direction(0, 1), g.direction(1, 1), g.direction(2, 1)));
      itk::EncapsulateMetaData<std::string>(dict, "0028|0030",
                                            fmt::format("{:.9g}\\{:.9g}", g.spacing[1], g.spacing[0]));
      itk::EncapsulateMetaData<std::string>(dict, "0018|0050", fmt::format("{:.9g}", g.spacing[2]));
      io->SetMetaDataDictionary(dict);
      io->KeepOriginalUIDOn();
      io->SetNumberOfDimensions(3);
      for (unsigned a = 0; a < 3; ++a) {
        io->SetDimensions(a, a < 2 ? g.dims[a] : 1);
        io->SetSpacing(a, g.spacing[a]);
        io->SetOrigin(a, origin[a]);
        io->SetDirection(a, std::vector<double>{g.direction(0, a), g.direction(1, a), g.direction(2, a)});
      }
      io->SetPixelType(itk::CommonEnums::IOPixel::SCALAR);
      io->SetNumberOfComponents(1);
      io->SetComponentType(component_of(volume.type));
      const auto file = tmp.path() / fmt::format("slice_{:04d}.dcm", k);
      io->SetFileName(file.string());
      itk::ImageIORegion region(3);
      region.SetSize(0, g.dims[0]);
      region.SetSize(1, g.dims[1]);
      region.SetSize(2, 1);
      io->SetIORegion(region);
      const std::string buffer = from_float(volume.values.data() + k * slice, slice, volume.type);
      io->Write(buffer.data());
      out.emplace_back(dir / file.filename(), read_file(file));
    }
  } catch (const itk::ExceptionObject& e) {
    throw IoError(dir.string(), itk_reason(e));
  }
  return out;
}

std::vector<std::pair<std::filesystem::path, std::string>> encode_itk(const Volume& volume,
                                                                      const std::filesystem::path& path) {
  auto io = io_for(path);
  if (!io)
    throw InputError("command line", "--output", "a .nrrd, .nhdr, .nii, .nii.gz, .mha or .mhd file expected");
  const ScratchDir tmp(&volume);
  const auto file = tmp.path() / path.filename();
  std::vector<std::pair<std::filesystem::path, std::string>> out;
  try {
    const auto& g = volume.geometry;
    io->SetNumberOfDimensions(3);
    for (unsigned a = 0; a < 3; ++a) {
      io->SetDimensions(a, g.dims[a]);
      io->SetSpacing(a, g.spacing[a]);
      io->SetOrigin(a, g.origin[a]);
      io->SetDirection(a, std::vector<double>{g.direction(0, a), g.direction(1, a), g.direction(2, a)});
    }
    io->SetPixelType(itk::CommonEnums::IOPixel::SCALAR);
    io->SetNumberOfComponents(1);
    io->SetComponentType(component_of(volume.type));
    io->SetUseCompression(true);
    io->SetFileName(file.string());
    itk::ImageIORegion region(3);
    for (unsigned a = 0; a < 3; ++a) region.SetSize(a, g.dims[a]);
    io->SetIORegion(region);
    const std::string buffer = from_float(volume.values.data(), volume.values.size(), volume.type);
    io->Write(buffer.data());
    // Formats with detached data (.nhdr, .mhd) write two files.
    for (const auto& entry : std::filesystem::directory_iterator(tmp.path()))
      out.emplace_back(path.parent_path() / entry.path().filename(), read_file(entry.path()));
  } catch (const itk::ExceptionObject& e) {
    throw IoError(path.string(), itk_reason(e));
  }
  return out;
}

}  // namespace serpentine::detail
