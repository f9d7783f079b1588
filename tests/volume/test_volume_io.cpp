// SPDX-License-Identifier: GPL-3.0-or-later
// Volume readers and writers: round trips through every format, hand-made files, real data from
// Debian packages, and bad input of every kind the issue lists.
#include <gtest/gtest.h>
#include <zlib.h>

#include <Eigen/LU>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "scratch_files.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/samples.h"
#include "serpentine/volume/surface.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine {
namespace {

namespace fs = std::filesystem;

using test::scratch;
using test::write_volume;

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The error a reader gives, or "" when it reads.
std::string read_error(const fs::path& path) {
  try {
    read_volume(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VolumeIo, EveryWritableFormatRoundTripsGeometryAndValues) {
  const SampleVolume sphere = make_sample("sphere", 32);
  const SampleVolume vessel = make_sample("vessel", 24);
  for (const std::string ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd", ".vdb"}) {
    for (const Volume* v : {&sphere.labels, &*vessel.intensity}) {
      SCOPED_TRACE(ext + " " + scalar_type_name(v->type));
      const Volume back = read_volume(write_volume(*v, std::string("rt") + scalar_type_name(v->type) + ext));
      EXPECT_EQ(back.geometry.dims, v->geometry.dims);
      // NIfTI stores its placement in single precision.
      const double tol = ext.rfind(".nii", 0) == 0 ? 1e-4 : 1e-6;
      EXPECT_LT((back.geometry.spacing - v->geometry.spacing).cwiseAbs().maxCoeff(), tol);
      EXPECT_LT((back.geometry.origin - v->geometry.origin).cwiseAbs().maxCoeff(), tol);
      EXPECT_LT((back.geometry.direction - v->geometry.direction).cwiseAbs().maxCoeff(), tol);
      EXPECT_EQ(back.values, v->values);
      if (ext != ".vdb") {
        EXPECT_EQ(back.type, v->type);
      }
    }
  }
}

TEST(VolumeIo, DicomSeriesRoundTrip) {
  // The sphere's anisotropic, rotated grid as one DICOM file per slice, read back as a series.
  const Volume v = make_sample("sphere", 32).labels;
  const fs::path dir = scratch("dicom_series");
  fs::remove_all(dir);
  const auto files = encode_volume(v, dir);
  ASSERT_EQ(files.size(), std::size_t(v.geometry.dims[2]));
  fs::create_directories(dir);
  for (const auto& [file, bytes] : files) write_file_atomically(file, bytes);
  const Volume back = read_volume(dir);
  EXPECT_EQ(back.geometry.dims, v.geometry.dims);
  EXPECT_LT((back.geometry.spacing - v.geometry.spacing).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((back.geometry.origin - v.geometry.origin).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((back.geometry.direction - v.geometry.direction).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(back.values, v.values);
  // A directory without DICOM files is an input error.
  fs::create_directories(scratch("empty_dir"));
  EXPECT_NE(read_error(scratch("empty_dir")), "");
}

TEST(VolumeIo, RawWithSidecarHeader) {
  // Big-endian uint16, 3x2x2, with a 4-byte preamble and a rotated placement.
  std::string bytes = "HEAD";
  for (int v = 0; v < 12; ++v) {
    const int value = 1000 + 37 * v;
    bytes += char(value >> 8);
    bytes += char(value & 0xff);
  }
  write_bytes(scratch("ct.raw"), bytes);
  write_bytes(scratch("ct.raw.json"),
              R"({"dims": [3, 2, 2], "type": "uint16", "endian": "big", "offset": 4, "spacing": [0.5, 0.5, 2],
                  "origin": [1, 2, 3], "direction": [0, -1, 0, 1, 0, 0, 0, 0, 1]})");
  for (const fs::path& p : {scratch("ct.raw"), scratch("ct.raw.json")}) {
    const Volume v = read_volume(p);
    EXPECT_EQ(v.type, ScalarType::u16);
    ASSERT_EQ(v.values.size(), 12u);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(v.values[i], 1000 + 37 * i);
    EXPECT_LT((v.geometry.index_to_world(Vec3(1, 0, 0)) - Vec3(1, 2.5, 3)).norm(), 1e-12);
  }
  // Too few bytes for the header's dims.
  write_bytes(scratch("short.raw"), bytes.substr(0, 20));
  write_bytes(scratch("short.raw.json"), R"({"dims": [3, 2, 2], "type": "uint16", "offset": 4})");
  EXPECT_NE(read_error(scratch("short.raw")).find("truncated"), std::string::npos);
  // Header errors name the field.
  try {
    parse_raw_header(R"({"dims": [3, 2], "type": "uint16"})", "h.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "dims");
  }
  EXPECT_THROW(parse_raw_header(R"({"dims": [3, 2, 2], "type": "complex"})", "h.json"), InputError);
  EXPECT_THROW(parse_raw_header(R"({"dims": [3, 2, 2], "type": "uint8", "colour": 1})", "h.json"),
               InputError);
}

std::string inr_file(int x, int y, int z, const std::string& type, int bits, const std::string& data) {
  std::string header = "#INRIMAGE-4#{\nXDIM=" + std::to_string(x) + "\nYDIM=" + std::to_string(y) +
                       "\nZDIM=" + std::to_string(z) + "\nVDIM=1\nTYPE=" + type +
                       "\nPIXSIZE=" + std::to_string(bits) + " bits\nCPU=decm\nVX=0.5\nVY=0.75\nVZ=2\n";
  header += std::string(256 - 4 - header.size(), '\n') + "##}\n";
  return header + data;
}

TEST(VolumeIo, InrimageThroughCgalImageIo) {
  std::string data;
  for (int i = 0; i < 24; ++i) {
    const float f = 0.25f * i - 2;
    data.append(reinterpret_cast<const char*>(&f), 4);
  }
  write_bytes(scratch("small.inr"), inr_file(4, 3, 2, "float", 32, data));
  const Volume v = read_volume(scratch("small.inr"));
  EXPECT_EQ(v.geometry.dims, (std::array<int, 3>{4, 3, 2}));
  EXPECT_EQ(v.geometry.spacing, Vec3(0.5, 0.75, 2));
  for (int i = 0; i < 24; ++i) EXPECT_EQ(v.values[i], 0.25f * i - 2);
  // Truncated data, a corrupt header, and dims whose data would not fit in memory.
  write_bytes(scratch("cut.inr"), inr_file(4, 3, 2, "float", 32, data.substr(0, 50)));
  EXPECT_NE(read_error(scratch("cut.inr")), "");
  write_bytes(scratch("bad.inr"), inr_file(4, 3, 2, "complex", 32, data));
  EXPECT_NE(read_error(scratch("bad.inr")).find("TYPE"), std::string::npos);
  write_bytes(scratch("huge.inr"), inr_file(1 << 20, 1 << 20, 1 << 10, "unsigned fixed", 8, data));
  EXPECT_NE(read_error(scratch("huge.inr")).find("memory"), std::string::npos);
  write_bytes(scratch("nan.inr"), inr_file(1, 1, 1, "float", 32, std::string("\x00\x00\xc0\x7f", 4)));
  EXPECT_NE(read_error(scratch("nan.inr")).find("finite"), std::string::npos);
}

// The tests' real data: Debian's libcgal-demo and insighttoolkit5-examples (cmake/setup.sh installs them).
fs::path cgal_image(const std::string& name) {
  const fs::path out = scratch(name);
  if (!fs::exists(out)) {
    const std::string tar = "/usr/share/doc/libcgal-dev/data.tar.gz";
    if (!fs::exists(tar)) return {};
    const std::string cmd = "tar -xzf " + tar + " -O data/images/" + name + " > " + out.string();
    if (std::system(cmd.c_str()) != 0) return {};
  }
  return out;
}

TEST(VolumeIo, RealLiverCtFromCgal) {
  const fs::path liver = cgal_image("liver.inr.gz");
  ASSERT_FALSE(liver.empty()) << "libcgal-demo's data.tar.gz is missing (bash cmake/setup.sh installs it)";
  const Volume v = read_volume(liver);
  EXPECT_EQ(v.geometry.dims, (std::array<int, 3>{438, 353, 165}));
  EXPECT_NEAR(v.geometry.spacing.x(), 0.617188, 1e-6);
  EXPECT_NEAR(v.geometry.spacing.z(), 1.33333, 1e-5);
  // The label histogram against a direct count of the file's bytes after its 256-byte header.
  gzFile f = gzopen(liver.c_str(), "rb");
  std::string raw(256 + v.geometry.voxel_count(), '\0');
  ASSERT_EQ(gzread(f, raw.data(), unsigned(raw.size())), int(raw.size()));
  gzclose(f);
  std::map<int, std::size_t> direct;
  for (std::size_t i = 256; i < raw.size(); ++i) ++direct[static_cast<unsigned char>(raw[i])];
  const auto histogram = label_histogram(v);
  EXPECT_EQ(histogram, direct);
  EXPECT_EQ(histogram.size(), 5u);
}

TEST(VolumeIo, RealMriFromItkExamples) {
  const fs::path dir = "/usr/share/doc/insighttoolkit5-examples/examples/Data";
  const fs::path t1 = dir / "KmeansTest_T1UCharRaw.nii.gz",
                 labels = dir / "KmeansTest_T1KmeansPrelimSegmentation.nii.gz";
  ASSERT_TRUE(fs::exists(t1)) << "insighttoolkit5-examples is missing (bash cmake/setup.sh installs it)";
  const Volume mri = read_volume(t1), seg = read_volume(labels);
  EXPECT_TRUE(mri.geometry.same_grid(seg.geometry));
  EXPECT_TRUE(integer_valued(mri));
  EXPECT_TRUE(integer_valued(seg));
  // NIfTI's RAS placement arrives in ITK's LPS: the direction is a proper rotation (det ±1).
  EXPECT_NEAR(std::abs(mri.geometry.direction.determinant()), 1.0, 1e-6);
  const auto h = label_histogram(seg);
  EXPECT_GE(h.size(), 3u);
  std::size_t total = 0;
  for (const auto& [id, n] : h) total += n;
  EXPECT_EQ(total, seg.geometry.voxel_count());
}

TEST(VolumeIo, BadMedicalFilesAreOneLineInputErrors) {
  const Volume v = make_sample("coax", 32).labels;
  // Truncated: half the bytes of a gzip NRRD.
  const fs::path good = write_volume(v, "cut_source.nrrd");
  const std::string bytes = read_file(good);
  write_bytes(scratch("cut.nrrd"), bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(read_error(scratch("cut.nrrd")), "");
  // A header whose dims would need more memory than the machine has: refused before allocating.
  write_bytes(scratch("huge.nhdr"),
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nendian: little\nencoding: "
              "raw\ndata file: "
              "huge.raw\n\n");
  write_bytes(scratch("huge.raw"), "");
  EXPECT_NE(read_error(scratch("huge.nhdr")).find("memory"), std::string::npos);
  // Unsupported types: 64-bit integers and vector voxels.
  write_bytes(scratch("long.nrrd"),
              std::string("NRRD0004\ntype: int64\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n") +
                  std::string(8, '\0'));
  EXPECT_NE(read_error(scratch("long.nrrd")).find("type"), std::string::npos);
  write_bytes(
      scratch("rgb.nrrd"),
      std::string("NRRD0004\ntype: uint8\ndimension: 4\nsizes: 3 1 1 1\nkinds: RGB-color domain domain "
                  "domain\nencoding: raw\n\n") +
          std::string(3, '\0'));
  EXPECT_NE(read_error(scratch("rgb.nrrd")), "");
  // NaN values in a float volume.
  Volume nan = v;
  nan.type = ScalarType::f32;
  nan.values[77] = std::nanf("");
  const std::string message = read_error(write_volume(nan, "nan.nrrd"));
  EXPECT_NE(message.find("finite"), std::string::npos) << message;
  EXPECT_NE(message.find("77"), std::string::npos) << message;
  // Not a volume at all, a missing file, an unknown extension.
  write_bytes(scratch("text.nii"), "this is not NIfTI");
  EXPECT_NE(read_error(scratch("text.nii")), "");
  EXPECT_NE(read_error(scratch("missing.nrrd")).find("does not exist"), std::string::npos);
  write_bytes(scratch("volume.xyz"), "?");
  EXPECT_NE(read_error(scratch("volume.xyz")).find("format"), std::string::npos);
  // Detached data must lie beside the header or below it: a header naming ../ or an absolute path
  // (/etc/passwd was read as voxels) is refused before anything is read; a subfolder is fine.
  for (const std::string& name : {std::string("../escape.raw"), std::string("/etc/passwd")}) {
    write_bytes(
        scratch("escape.nhdr"),
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: " + name + "\n\n");
    const std::string m = read_error(scratch("escape.nhdr"));
    EXPECT_NE(m.find("data file: a data file beside the header"), std::string::npos) << m;
  }
  write_bytes(scratch("escape.mhd"),
              "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
              "ElementDataFile = ../../etc/passwd\n");
  EXPECT_NE(read_error(scratch("escape.mhd")).find("beside the header"), std::string::npos);
  fs::create_directories(scratch("below"));
  write_bytes(scratch("below/cube.raw"), std::string(64, '\1'));
  write_bytes(
      scratch("below.nhdr"),
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: below/cube.raw\n\n");
  EXPECT_EQ(read_volume(scratch("below.nhdr")).values[63], 1.0f);
  // Every message is one line that starts with the file.
  for (const std::string f :
       {"cut.nrrd", "huge.nhdr", "long.nrrd", "text.nii", "escape.nhdr", "escape.mhd"}) {
    const std::string m = read_error(scratch(f));
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind(scratch(f).string(), 0), 0u) << m;
  }
}

TEST(LabelTable, ItkSnapAndSlicerFormats) {
  const LabelTable snap = parse_label_table(
      "# ITK-SNAP Label Description File\n"
      "    0     0    0    0        0  0  0    \"Clear Label\"\n"
      "    1   255    0    0        1  1  1    \"liver tissue\"\n"
      "   12     0  128  255        1  1  1    \"portal vein\"\n",
      "labels.txt");
  ASSERT_EQ(snap.size(), 3u);
  EXPECT_EQ(snap.at(1).name, "liver tissue");
  EXPECT_EQ(snap.at(12).color[1], 128.0 / 255);
  const LabelTable slicer = parse_label_table(
      "# Slicer colour table\n0 background 0 0 0 0\n3 bone 241 214 145 255\n", "colors.ctbl");
  EXPECT_EQ(slicer.at(3).name, "bone");
  EXPECT_EQ(resolve_labels({"bone", "0"}, slicer, "scene.json", "structure.labels"),
            (std::vector<int>{3, 0}));
  EXPECT_THROW(resolve_labels({"marrow"}, slicer, "scene.json", "structure.labels"), InputError);
  // Round trip of our own writer.
  EXPECT_EQ(parse_label_table(format_label_table(snap), "x").at(12).name, "portal vein");
  for (const char* bad :
       {"1 255 0 0 1 1 1 \"open quote\n", "x 1 2 3\n", "1 name 300 0 0\n", "1 a 1 2 3\n1 b 1 2 3\n", ""})
    EXPECT_THROW(parse_label_table(bad, "t.txt"), InputError) << bad;
}

}  // namespace
}  // namespace serpentine

namespace serpentine {
namespace {

// samples/volumes/ is what `serpentine sample` writes: the committed files cannot drift from it.
TEST(Samples, CommittedVolumesAreWhatTheGeneratorMakes) {
  for (const std::string name : {"vessel", "coax", "layered-cube"}) {
    const SampleVolume s = make_sample(name);
    const std::string dir = std::string(SERPENTINE_SAMPLES_DIR) + "/volumes/";
    const Volume labels = read_volume(dir + name + "_labels.nrrd");
    EXPECT_TRUE(labels.geometry.same_grid(s.labels.geometry, 1e-9)) << name;
    EXPECT_EQ(labels.values, s.labels.values) << name;
    EXPECT_EQ(read_label_table(dir + name + "_labels.txt").size(), s.table.size()) << name;
    if (s.intensity) {
      EXPECT_EQ(read_volume(dir + name + ".nrrd").values, s.intensity->values) << name;
    }
  }
}

}  // namespace
}  // namespace serpentine
