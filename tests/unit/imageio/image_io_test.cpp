// tests/unit/imageio/image_io_test.cpp — PNG/PGM/PPM round trips, caller-buffer reads, malformed input.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "imageio/image_io.hpp"
#include "replay/replay_writer.hpp"
#include "support/temp_dir.hpp"

namespace {

using hc::drivers::Image;

std::vector<std::uint8_t> pattern8(int w, int h, int c) {
  std::vector<std::uint8_t> v(static_cast<std::size_t>(w * h * c));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>((i * 37u + (i >> 7)) & 0xFF);
  return v;
}

TEST(ImageIo, Png8RoundTripRgbAndGrey) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  for (int c : {1, 3}) {
    const auto px = pattern8(33, 17, c);
    std::string err;
    const std::string path = dir + "/a" + std::to_string(c) + ".png";
    ASSERT_TRUE(hc::drivers::write_image8(path, 33, 17, c, px.data(), 33u * static_cast<unsigned>(c), err)) << err;
    Image img;
    ASSERT_TRUE(hc::drivers::read_image(path, img, err)) << err;
    EXPECT_EQ(img.width, 33);
    EXPECT_EQ(img.height, 17);
    EXPECT_EQ(img.channels, c);
    EXPECT_EQ(img.bits, 8);
    EXPECT_EQ(img.pixels8, px);
  }
}

TEST(ImageIo, Png16AndPgm16RoundTrip) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  Image src;
  src.width = 20;
  src.height = 9;
  src.channels = 1;
  src.bits = 16;
  for (int i = 0; i < 180; ++i) src.pixels16.push_back(static_cast<std::uint16_t>(i * 361 + 7));
  std::string err;
  for (const char* ext : {".png", ".pgm"}) {
    const std::string path = dir + "/d" + ext;
    ASSERT_TRUE(hc::drivers::write_image(path, src, err)) << err;
    Image back;
    ASSERT_TRUE(hc::drivers::read_image(path, back, err)) << err;
    EXPECT_EQ(back.bits, 16) << ext;
    EXPECT_EQ(back.pixels16, src.pixels16) << ext;
  }
  // write_pgm16 with a stride larger than the row
  std::vector<std::uint16_t> strided(9 * 24, 0xBEEF);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 20; ++x) strided[static_cast<std::size_t>(y * 24 + x)] = src.pixels16[static_cast<std::size_t>(y * 20 + x)];
  ASSERT_TRUE(hc::drivers::write_pgm16(dir + "/s.pgm", 20, 9, strided.data(), 24, err)) << err;
  Image back;
  ASSERT_TRUE(hc::drivers::read_image(dir + "/s.pgm", back, err)) << err;
  EXPECT_EQ(back.pixels16, src.pixels16);
}

TEST(ImageIo, PpmRoundTripAndReadIntoConverts) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  const auto rgb = pattern8(16, 8, 3);
  std::string err;
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/c.ppm", 16, 8, 3, rgb.data(), 48, err)) << err;
  Image img;
  ASSERT_TRUE(hc::drivers::read_image(dir + "/c.ppm", img, err)) << err;
  EXPECT_EQ(img.pixels8, rgb);
  // grey PNG read into an RGB buffer with padding: every channel equals the grey value
  const auto grey = pattern8(16, 8, 1);
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/g.png", 16, 8, 1, grey.data(), 16, err)) << err;
  std::vector<std::uint8_t> buf(64 * 8, 0xAA);
  ASSERT_TRUE(hc::drivers::read_image_into(dir + "/g.png", 16, 8, 3, buf.data(), buf.size(), 64, err)) << err;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 16; ++x)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(buf[static_cast<std::size_t>(y * 64 + x * 3 + k)], grey[static_cast<std::size_t>(y * 16 + x)]);
    EXPECT_EQ(buf[static_cast<std::size_t>(y * 64 + 48)], 0xAA);  // padding untouched
  }
  // RGB PPM read into a grey buffer: a grey RGB pixel stays the same value
  std::vector<std::uint8_t> g3(16 * 8 * 3);
  for (std::size_t i = 0; i < g3.size(); ++i) g3[i] = static_cast<std::uint8_t>(i / 3);
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/g3.ppm", 16, 8, 3, g3.data(), 48, err)) << err;
  std::vector<std::uint8_t> g1(16 * 8);
  ASSERT_TRUE(hc::drivers::read_image_into(dir + "/g3.ppm", 16, 8, 1, g1.data(), g1.size(), 16, err)) << err;
  for (std::size_t i = 0; i < g1.size(); ++i) ASSERT_EQ(g1[i], static_cast<std::uint8_t>(i));
}

TEST(ImageIo, ReadIntoRejectsWrongSizeAndSmallBuffer) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  const auto px = pattern8(10, 10, 3);
  std::string err;
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/x.png", 10, 10, 3, px.data(), 30, err)) << err;
  std::vector<std::uint8_t> buf(300);
  EXPECT_FALSE(hc::drivers::read_image_into(dir + "/x.png", 12, 10, 3, buf.data(), buf.size(), 36, err));
  EXPECT_NE(err.find("x.png"), std::string::npos);
  EXPECT_FALSE(hc::drivers::read_image_into(dir + "/x.png", 10, 10, 3, buf.data(), 299, 30, err));
  EXPECT_TRUE(hc::drivers::read_image_into(dir + "/x.png", 10, 10, 3, buf.data(), 300, 30, err)) << err;
  EXPECT_EQ(buf, px);
}

TEST(ImageIo, MalformedFilesFailCleanly) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  std::string err;
  Image img;
  EXPECT_FALSE(hc::drivers::read_image(dir + "/missing.png", img, err));
  // a truncated PNG: the first 60 bytes of a valid file
  const auto px = pattern8(40, 40, 3);
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/ok.png", 40, 40, 3, px.data(), 120, err)) << err;
  std::FILE* f = std::fopen((dir + "/ok.png").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::vector<char> bytes(60);
  ASSERT_EQ(std::fread(bytes.data(), 1, 60, f), 60u);
  std::fclose(f);
  f = std::fopen((dir + "/trunc.png").c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  err.clear();
  EXPECT_FALSE(hc::drivers::read_image(dir + "/trunc.png", img, err));
  EXPECT_NE(err.find("trunc.png"), std::string::npos);
  std::vector<std::uint8_t> buf(40 * 40 * 3);
  EXPECT_FALSE(hc::drivers::read_image_into(dir + "/trunc.png", 40, 40, 3, buf.data(), buf.size(), 120, err));
  // garbage and a lying PGM header
  for (const char* text : {"hello world", "P5\n10 10\n255\nshort", "P5\n-3 2\n255\n", "P7\n1 1\n255\nx"}) {
    f = std::fopen((dir + "/bad.pgm").c_str(), "wb");
    std::fputs(text, f);
    std::fclose(f);
    EXPECT_FALSE(hc::drivers::read_image(dir + "/bad.pgm", img, err)) << text;
  }
  // unsupported combinations are refused, not written
  EXPECT_FALSE(hc::drivers::write_image8(dir + "/rgb.pgm", 4, 4, 3, px.data(), 12, err));
  EXPECT_FALSE(hc::drivers::write_image8(dir + "/x.bmp", 4, 4, 3, px.data(), 12, err));
}

TEST(ImageIo, LyingHeaderCostsNoPixelMemory) {
  // A few bytes whose header claims a large image fail before the pixels are allocated (a
  // 20-byte "P5 65535 65535 255" asked for 4 GB: found by tests/fuzz/fuzz_image_io.cpp).
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  std::string err;
  for (const char* text : {"P5\n8000 8000\n255\nshort", "P6\n3000 3000\n65535\nshort"}) {
    std::FILE* f = std::fopen((dir + "/lie.pgm").c_str(), "wb");
    std::fputs(text, f);
    std::fclose(f);
    Image img;
    EXPECT_FALSE(hc::drivers::read_image(dir + "/lie.pgm", img, err)) << text;
    EXPECT_NE(err.find("lie.pgm"), std::string::npos) << err;
    EXPECT_EQ(img.pixels8.capacity() + img.pixels16.capacity(), 0u) << text;
  }
  // A valid 1 x 1 PNG whose IHDR (CRC recomputed) says 8000 x 8000.
  const std::uint8_t one = 7;
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/one.png", 1, 1, 1, &one, 1, err)) << err;
  std::FILE* f = std::fopen((dir + "/one.png").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::vector<std::uint8_t> png(4096);
  png.resize(std::fread(png.data(), 1, png.size(), f));
  std::fclose(f);
  ASSERT_GT(png.size(), 33u);
  for (int i : {16, 20}) {
    png[i] = 0;
    png[i + 1] = 0;
    png[i + 2] = 8000 >> 8;
    png[i + 3] = 8000 & 0xFF;
  }
  const std::uint32_t crc = static_cast<std::uint32_t>(crc32(0, png.data() + 12, 17));
  for (int k = 0; k < 4; ++k) png[29 + k] = static_cast<std::uint8_t>(crc >> (24 - 8 * k));
  f = std::fopen((dir + "/lie.png").c_str(), "wb");
  std::fwrite(png.data(), 1, png.size(), f);
  std::fclose(f);
  Image img;
  EXPECT_FALSE(hc::drivers::read_image(dir + "/lie.png", img, err));
  EXPECT_NE(err.find("lie.png"), std::string::npos) << err;
  EXPECT_EQ(img.pixels8.capacity() + img.pixels16.capacity(), 0u);
}

TEST(ImageIo, ArenaReaderMatchesTheLibpngReaderAndReportsAFullArena) {
  const hc::test::TempDir tmp("hc_imageio_");
  const std::string dir = tmp.path();
  const auto px = pattern8(640, 480, 3);
  std::string err;
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/big.png", 640, 480, 3, px.data(), 1920, err)) << err;
  ASSERT_TRUE(hc::drivers::write_image8(dir + "/big.ppm", 640, 480, 3, px.data(), 1920, err)) << err;
  hc::drivers::ImageReader reader;
  std::vector<std::uint8_t> a(px.size()), b(px.size());
  for (const char* name : {"/big.png", "/big.ppm"}) {
    std::fill(a.begin(), a.end(), 0);
    ASSERT_TRUE(reader.read_into((dir + name).c_str(), 640, 480, 3, a.data(), a.size(), 1920, err)) << err;
    EXPECT_EQ(a, px) << name;
  }
  // grey conversion agrees with the allocating reader
  ASSERT_TRUE(reader.read_into((dir + "/big.png").c_str(), 640, 480, 1, a.data(), a.size(), 640, err)) << err;
  ASSERT_TRUE(hc::drivers::read_image_into(dir + "/big.png", 640, 480, 1, b.data(), b.size(), 640, err)) << err;
  EXPECT_TRUE(std::equal(a.begin(), a.begin() + 640 * 480, b.begin()));
  EXPECT_GT(reader.arena_peak_bytes(), 0u);
  EXPECT_EQ(reader.arena_overflows(), 0u);
  // An arena too small for zlib's window: the read fails cleanly and is counted.
  hc::drivers::ImageReader tiny(4096);
  EXPECT_FALSE(tiny.read_into((dir + "/big.png").c_str(), 640, 480, 3, a.data(), a.size(), 1920, err));
  EXPECT_GT(tiny.arena_overflows(), 0u);
  EXPECT_NE(err.find("big.png"), std::string::npos);
  // Truncated and missing files fail without crashing.
  std::FILE* f = std::fopen((dir + "/big.png").c_str(), "rb");
  std::vector<char> head(3000);
  ASSERT_EQ(std::fread(head.data(), 1, head.size(), f), head.size());
  std::fclose(f);
  f = std::fopen((dir + "/cut.png").c_str(), "wb");
  std::fwrite(head.data(), 1, head.size(), f);
  std::fclose(f);
  EXPECT_FALSE(reader.read_into((dir + "/cut.png").c_str(), 640, 480, 3, a.data(), a.size(), 1920, err));
  EXPECT_FALSE(reader.read_into((dir + "/none.png").c_str(), 640, 480, 3, a.data(), a.size(), 1920, err));
  EXPECT_FALSE(reader.read_into((dir + "/big.png").c_str(), 320, 240, 3, a.data(), a.size(), 960, err));
}

TEST(ImageIo, FrameNamesAreSixDigits) {
  EXPECT_EQ(hc::drivers::replay_frame_name(0), "000000");
  EXPECT_EQ(hc::drivers::replay_frame_name(1234), "001234");
}

}  // namespace
