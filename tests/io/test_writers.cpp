// TUM, CSV and PCD files: written, read back (by our readers and by plain text parsing), and flushed per row.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "liuw/io/writers.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Writers, TumRoundTripAndFormat) {
  test::TempDir dir;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 2).normalized()));
  {
    TumWriter w(dir.file("t.tum"));
    w.write(1650000000.123456789, {1.5, -2.25, 3.0}, q);
    w.write(1650000000.2, {0, 0, 0}, Eigen::Quaterniond::Identity());
    // Flushed per pose: readable before the writer is closed.
    EXPECT_EQ(read_tum(dir.file("t.tum")).size(), 2u);
  }
  const std::string text = slurp(dir.file("t.tum"));
  EXPECT_EQ(text.substr(0, text.find(' ')), "1650000000.123456717");  // %.9f of the nearest double
  const auto poses = read_tum(dir.file("t.tum"));
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses[0].t, 1650000000.123456789, 1e-6);
  EXPECT_LT((poses[0].p_G_I - Eigen::Vector3d(1.5, -2.25, 3.0)).norm(), 1e-9);
  EXPECT_LT(poses[0].q_G_I.angularDistance(q), 1e-8);
  EXPECT_DOUBLE_EQ(poses[1].q_G_I.w(), 1.0);
}

TEST(Writers, TumReaderRejectsMalformedLines) {
  test::TempDir dir;
  std::ofstream(dir.file("bad.tum")) << "# comment\n1 2 3 4 0 0 0 1\n1 2 3\n";
  try {
    read_tum(dir.file("bad.tum"));
    ADD_FAILURE();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tum:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_tum(dir.file("absent.tum")), FileError);
}

TEST(Writers, CsvHeaderRowsQuotingAndFlush) {
  test::TempDir dir;
  CsvWriter w(dir.file("s.csv"), {"t", "mode", "x"});
  w.write_row(std::vector<double>{1.5, 2.0, 1e-12});
  EXPECT_EQ(slurp(dir.file("s.csv")), "t,mode,x\n1.5,2,1e-12\n");  // on disk before the writer closes
  w.write_row({CsvWriter::cell(2.25), "LIO, degenerate", "say \"hi\""});
  w.write_row(std::vector<double>{std::nan(""), 0.0, -3.0});
  EXPECT_EQ(slurp(dir.file("s.csv")), "t,mode,x\n1.5,2,1e-12\n2.25,\"LIO, degenerate\",\"say \"\"hi\"\"\"\nnan,0,-3\n");
  EXPECT_THROW(w.write_row(std::vector<double>{1.0}), FileError);
  EXPECT_THROW(CsvWriter(dir.file("no/such/dir.csv"), {"a"}), FileError);
}

TEST(Writers, PcdBinaryRoundTripAndHeader) {
  test::TempDir dir;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 1000; ++i) pts.emplace_back(0.5f * i, -1.0f * i, 1e-3f * i);
  write_pcd(dir.file("m.pcd"), pts);
  const std::string text = slurp(dir.file("m.pcd"));
  const std::string header_end = "DATA binary\n";
  const size_t data = text.find(header_end) + header_end.size();
  EXPECT_NE(text.find("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000\n"),
            std::string::npos);
  EXPECT_EQ(text.size() - data, 1000u * 12u);
  EXPECT_EQ(read_pcd(dir.file("m.pcd")), pts);
  write_pcd(dir.file("empty.pcd"), {});
  EXPECT_TRUE(read_pcd(dir.file("empty.pcd")).empty());
}

TEST(Writers, PcdReaderAsciiExtraFieldsAndErrors) {
  test::TempDir dir;
  std::ofstream(dir.file("a.pcd")) << "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
                                      "COUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3 9\n4 5 6 9\n";
  const auto pts = read_pcd(dir.file("a.pcd"));
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[1], Eigen::Vector3f(4, 5, 6));
  std::ofstream(dir.file("t.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                      "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA binary\n0123456789ab";
  EXPECT_THROW(read_pcd(dir.file("t.pcd")), FileError);
  std::ofstream(dir.file("n.pcd")) << "hello\n";
  EXPECT_THROW(read_pcd(dir.file("n.pcd")), FileError);
}

TEST(Writers, PcdStreamWriterWritesWhatWritePcdWrites) {
  test::TempDir dir;
  for (const size_t n : {size_t{0}, size_t{1}, size_t{12345}}) {
    std::vector<Eigen::Vector3f> pts;
    for (size_t i = 0; i < n; ++i) pts.emplace_back(0.5f * i, -1.0f * i, 1e3f + i);
    write_pcd(dir.file("a.pcd"), pts);
    {
      PcdStreamWriter w(dir.file("b.pcd"));
      for (const auto& p : pts) w.add(p);
      EXPECT_EQ(w.size(), n);
      EXPECT_TRUE(std::filesystem::exists(dir.file("b.pcd.part")));
      w.finish();
    }
    EXPECT_EQ(slurp(dir.file("b.pcd")), slurp(dir.file("a.pcd"))) << n;
    EXPECT_FALSE(std::filesystem::exists(dir.file("b.pcd.part")));
    EXPECT_EQ(read_pcd(dir.file("b.pcd")).size(), n);
  }
  EXPECT_THROW(PcdStreamWriter(dir.file("no/such/dir/c.pcd")), FileError);
}

TEST(Writers, PcdStreamWriterSavesRepeatedlyAndCleansUpOnlyWhatWasSaved) {
  test::TempDir dir;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 100; ++i) pts.emplace_back(0.25f * i, 1.0f, -2.0f * i);
  {
    PcdStreamWriter w(dir.file("m.pcd"));
    for (int i = 0; i < 40; ++i) w.add(pts[i]);
    w.save();  // the first 40, as write_pcd writes them
    write_pcd(dir.file("want.pcd"), std::vector<Eigen::Vector3f>(pts.begin(), pts.begin() + 40));
    EXPECT_EQ(slurp(dir.file("m.pcd")), slurp(dir.file("want.pcd")));
    for (int i = 40; i < 100; ++i) w.add(pts[i]);
    w.save();  // all 100: the file is replaced, no temporary left
    EXPECT_FALSE(std::filesystem::exists(dir.file("m.pcd.tmp")));
  }
  write_pcd(dir.file("want.pcd"), pts);
  EXPECT_EQ(slurp(dir.file("m.pcd")), slurp(dir.file("want.pcd")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.pcd.part")));  // the last save held every point
  {
    PcdStreamWriter w(dir.file("n.pcd"));
    w.add(pts[0]);
    w.save();
    w.add(pts[1]);  // not saved: the part file keeps both points
  }
  EXPECT_EQ(std::filesystem::file_size(dir.file("n.pcd.part")), 2u * 12u);
  EXPECT_EQ(read_pcd(dir.file("n.pcd")).size(), 1u);
}

}  // namespace
}  // namespace liuw::io
