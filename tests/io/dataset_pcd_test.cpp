// ReadScan against hostile PCD headers (issue 18): every header field is checked against the
// bytes that follow it, and every refusal is a Status naming the field, never an exception,
// an allocation of what the header claims or a read past the data.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "io/dataset.h"
#include "test_paths.h"

namespace cmap {
namespace {

// A binary PCD header with the given FIELDS/SIZE/TYPE/COUNT/POINTS lines, then `data`.
std::string Pcd(const std::string& fields, const std::string& size, const std::string& type,
                const std::string& count, const std::string& points, const std::string& data,
                const std::string& kind = "binary") {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count +
         "\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + kind + "\n" + data;
}

class PcdFile {
 public:
  PcdFile() : dir_("cmap_pcd_test") {}
  // Writes `contents` and reads it back through ReadScan.
  StatusOr<ScanCloud> Read(const std::string& contents) {
    const std::string path = (dir_.path() / "scan.pcd").string();
    std::ofstream(path, std::ios::binary) << contents;
    return ReadScan(path);
  }

 private:
  testing::ScratchDir dir_;
};

void ExpectRefused(const StatusOr<ScanCloud>& read, const std::string& word) {
  ASSERT_FALSE(read.ok()) << "read " << read->xyz.cols() << " points";
  EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(read.status().message().find(word), std::string::npos) << read.status().message();
}

const std::string kOnePoint(12, '\0');  // x y z = 0 0 0

TEST(DatasetPcd, AWellFormedPointIsRead) {
  PcdFile f;
  auto read = f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "1", kOnePoint));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->xyz.cols(), 1);
}

TEST(DatasetPcd, AHugePointCountIsAnErrorNamingPoints) {
  PcdFile f;  // before issue 18 this threw std::bad_alloc out of ReadScan
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "4000000000", kOnePoint)), "POINTS");
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "4000000000", "0 0 0\n", "ascii")),
                "POINTS");
}

TEST(DatasetPcd, APointCountWhoseByteCountOverflowsIsAnError) {
  PcdFile f;  // 2^62 points of 12 bytes wrap a 64-bit byte count to a small number
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "4611686018427387904", kOnePoint)),
                "POINTS");
}

TEST(DatasetPcd, TruncatedDataIsAnError) {
  PcdFile f;
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "2", kOnePoint)), "POINTS");
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "2", "0 0 0\n", "ascii")), "POINTS");
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "2", "0 0 0 a b c\n", "ascii")), "point 1");
}

TEST(DatasetPcd, AnRgbFieldSmallerThanFourBytesIsAnError) {
  PcdFile f;  // rgb was read as 4 bytes whatever its SIZE: 3 bytes past the last record
  ExpectRefused(f.Read(Pcd("x y z rgb", "4 4 4 1", "F F F U", "1 1 1 1", "1", std::string(13, '\0'))),
                "rgb");
}

TEST(DatasetPcd, AZeroCountOnAnAxisIsAnError) {
  PcdFile f;  // z with COUNT 0 took no bytes in the record but was still read: 4 bytes past it
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 0", "1", std::string(8, '\0'))), "COUNT");
}

TEST(DatasetPcd, NegativeOrHugeSizeAndCountAreErrors) {
  PcdFile f;
  const std::string data(64, '\0');
  ExpectRefused(f.Read(Pcd("x y z i", "4 4 4 -8", "F F F F", "1 1 1 1", "1", data)), "SIZE");
  ExpectRefused(f.Read(Pcd("x y z i", "4 4 4 3", "F F F F", "1 1 1 1", "1", data)), "SIZE");
  ExpectRefused(f.Read(Pcd("x y z i", "4 4 4 4", "F F F F", "1 1 1 -3", "1", data)), "COUNT");
  ExpectRefused(f.Read(Pcd("x y z i", "4 4 4 8", "F F F F", "1 1 1 2147483647", "1", data)), "COUNT");
}

TEST(DatasetPcd, SizeOrCountWithTooFewValuesIsAnError) {
  PcdFile f;
  ExpectRefused(f.Read(Pcd("x y z", "4 4", "F F F", "1 1 1", "1", kOnePoint)), "SIZE");
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1", "1", kOnePoint)), "COUNT");
}

TEST(DatasetPcd, AHeaderEndingWithoutANewlineIsAnError) {
  PcdFile f;  // the data offset was one past the end: substr threw std::out_of_range
  const std::string header = Pcd("x y z", "4 4 4", "F F F", "1 1 1", "0", "", "ascii");
  auto read = f.Read(header.substr(0, header.size() - 1));
  ASSERT_TRUE(read.ok()) << read.status().ToString();  // zero points need no data
  EXPECT_EQ(read->xyz.cols(), 0);
  ExpectRefused(f.Read(Pcd("x y z", "4 4 4", "F F F", "1 1 1", "1", "", "ascii").substr(0, header.size() - 1)),
                "POINTS");
}

}  // namespace
}  // namespace cmap
