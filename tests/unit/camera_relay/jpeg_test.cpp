// JPEG round trip, corrupt data, colour conversion and the frame encoder's paths.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sa/camera_relay/encoder.hpp"
#include "sa/camera_relay/image_io.hpp"
#include "sa/camera_relay/jpeg.hpp"
#include "sa/common/error.hpp"

namespace {

using namespace sa::camera_relay;

// Smooth gradients with a few hard-edged blocks: what camera frames of the scene look like.
RgbImage test_image(int w, int h) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.row(y) + 3 * x;
      p[0] = static_cast<uint8_t>(255.0 * x / (w - 1));
      p[1] = static_cast<uint8_t>(255.0 * y / (h - 1));
      p[2] = static_cast<uint8_t>(128 + 100 * std::sin(0.02 * (x + y)));
      if (x > w / 4 && x < w / 2 && y > h / 4 && y < h / 2) {
        p[0] = 235;
        p[1] = 120;
        p[2] = 30;
      }
    }
  }
  return im;
}

double psnr(const RgbImage& a, const RgbImage& b, double* mean_abs = nullptr) {
  double se = 0.0, ae = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i]) - double(b.pixels[i]);
    se += d * d;
    ae += std::abs(d);
  }
  const double n = double(a.pixels.size());
  if (mean_abs) *mean_abs = ae / n;
  return 10.0 * std::log10(255.0 * 255.0 / (se / n));
}

TEST(Jpeg, RoundTripKeepsSizeAndContentWithinJpegTolerance) {
  const RgbImage in = test_image(640, 480);
  JpegEncoder enc(80);
  JpegDecoder dec;
  std::span<const uint8_t> bytes;
  ASSERT_TRUE(enc.encode_rgb(in.pixels.data(), in.width, in.height, bytes)) << enc.error();
  // Compressed well below raw size (921600 bytes), a valid JFIF stream.
  EXPECT_LT(bytes.size(), 200000u);
  EXPECT_EQ(detect_image_type(bytes.data(), bytes.size()), ImageFileType::jpeg);
  RgbImage out;
  ASSERT_TRUE(dec.decode_rgb(bytes.data(), bytes.size(), out)) << dec.error();
  EXPECT_EQ(out.width, 640);
  EXPECT_EQ(out.height, 480);
  double mae = 0.0;
  const double p = psnr(in, out, &mae);
  EXPECT_GT(p, 32.0);
  EXPECT_LT(mae, 3.0);
  // Inside the orange block, away from its edges, the colour survives to a few levels.
  const Rgb c = out.at(240, 180);
  EXPECT_NEAR(c.r, 235, 6);
  EXPECT_NEAR(c.g, 120, 6);
  EXPECT_NEAR(c.b, 30, 8);
}

TEST(Jpeg, HigherQualityMeansSmallerErrorAndLargerFiles) {
  const RgbImage in = test_image(320, 240);
  JpegDecoder dec;
  double last_psnr = 0.0;
  size_t last_size = 0;
  for (int q : {30, 60, 90}) {
    JpegEncoder enc(q, 320, 240);
    std::span<const uint8_t> bytes;
    ASSERT_TRUE(enc.encode_rgb(in.pixels.data(), 320, 240, bytes));
    RgbImage out;
    ASSERT_TRUE(dec.decode_rgb(bytes.data(), bytes.size(), out));
    const double p = psnr(in, out);
    EXPECT_GT(p, last_psnr) << "q " << q;
    EXPECT_GT(bytes.size(), last_size) << "q " << q;
    last_psnr = p;
    last_size = bytes.size();
  }
}

TEST(Jpeg, LargerFrameThanConfiguredStillEncodes) {
  const RgbImage in = test_image(800, 600);
  JpegEncoder enc(80, 64, 64);
  std::span<const uint8_t> bytes;
  ASSERT_TRUE(enc.encode_rgb(in.pixels.data(), 800, 600, bytes));
  JpegDecoder dec;
  int w = 0, h = 0;
  EXPECT_TRUE(dec.header(bytes.data(), bytes.size(), w, h));
  EXPECT_EQ(w, 800);
  EXPECT_EQ(h, 600);
}

TEST(Jpeg, CorruptOrTruncatedDataIsAnErrorNotACrash) {
  const RgbImage in = test_image(160, 120);
  JpegEncoder enc(80, 160, 120);
  std::span<const uint8_t> bytes;
  ASSERT_TRUE(enc.encode_rgb(in.pixels.data(), 160, 120, bytes));
  std::vector<uint8_t> data(bytes.begin(), bytes.end());
  JpegDecoder dec;
  RgbImage out;
  // Truncated in the middle of the entropy-coded data.
  EXPECT_FALSE(dec.decode_rgb(data.data(), data.size() / 2, out));
  EXPECT_FALSE(dec.error().empty());
  // Random bytes behind a valid-looking start marker.
  std::mt19937 rng(7);
  std::vector<uint8_t> junk(4000);
  for (auto& b : junk) b = static_cast<uint8_t>(rng());
  junk[0] = 0xFF;
  junk[1] = 0xD8;
  junk[2] = 0xFF;
  EXPECT_FALSE(dec.decode_rgb(junk.data(), junk.size(), out));
  EXPECT_FALSE(dec.decode_rgb(nullptr, 0, out));
  EXPECT_THROW(JpegEncoder(0), sa::ConfigError);
  EXPECT_THROW(JpegEncoder(101), sa::ConfigError);
}

TEST(ImageIo, PngRoundTripIsExactAndTypeIsDetectedFromContent) {
  const RgbImage in = test_image(97, 31);  // odd sizes on purpose
  const std::string path = ::testing::TempDir() + "/sa_camera_png_test.jpg";  // wrong extension on purpose
  write_png(path, in);
  std::vector<uint8_t> bytes;
  std::string err;
  ASSERT_TRUE(read_file_bytes(path, bytes, err)) << err;
  EXPECT_EQ(detect_image_type(bytes.data(), bytes.size()), ImageFileType::png);
  JpegDecoder dec;
  RgbImage out;
  ASSERT_TRUE(decode_image(bytes.data(), bytes.size(), dec, out, err)) << err;
  EXPECT_EQ(out.width, 97);
  EXPECT_EQ(out.height, 31);
  EXPECT_EQ(out.pixels, in.pixels);
  // A PNG cut short is rejected.
  EXPECT_FALSE(decode_image(bytes.data(), bytes.size() / 2, dec, out, err));
  EXPECT_FALSE(err.empty());
}

TEST(ColourConversion, YuyvToRgbMatchesBt601LimitedRange) {
  // Independent reference values: (Y, U, V) of BT.601 limited-range colour bars.
  struct Case {
    uint8_t y, u, v;
    int r, g, b;
  };
  const Case cases[] = {
      {235, 128, 128, 255, 255, 255},  // white
      {16, 128, 128, 0, 0, 0},         // black
      {81, 90, 240, 255, 0, 0},        // red
      {145, 54, 34, 0, 255, 0},        // green
      {41, 240, 110, 0, 0, 255},       // blue
      {126, 128, 128, 128, 128, 128},  // mid grey
  };
  for (const auto& c : cases) {
    const uint8_t yuyv[4] = {c.y, c.u, c.y, c.v};
    uint8_t rgb[6];
    yuyv_to_rgb(yuyv, 2, 1, rgb);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(rgb[3 * k], c.r, 3) << int(c.y);
      EXPECT_NEAR(rgb[3 * k + 1], c.g, 3) << int(c.y);
      EXPECT_NEAR(rgb[3 * k + 2], c.b, 3) << int(c.y);
    }
  }
}

TEST(FrameEncoder, RawPassesPixelsJpegPassesMjpegAndYuyvIsConverted) {
  const RgbImage in = test_image(64, 48);
  Frame f;
  f.format = PixelFormat::rgb8;
  f.width = 64;
  f.height = 48;
  f.data = in.pixels.data();
  f.size = in.pixels.size();
  EncodedFrame out;
  FrameEncoder raw(OutputFormat::raw_rgb8, 80, 64, 48);
  ASSERT_TRUE(raw.encode(f, out));
  EXPECT_EQ(out.bytes.size(), in.pixels.size());
  EXPECT_TRUE(std::equal(out.bytes.begin(), out.bytes.end(), in.pixels.begin()));

  FrameEncoder jpeg(OutputFormat::jpeg, 80, 64, 48);
  ASSERT_TRUE(jpeg.encode(f, out));
  const std::vector<uint8_t> encoded(out.bytes.begin(), out.bytes.end());
  // An MJPEG device frame goes out unchanged.
  Frame mj;
  mj.format = PixelFormat::jpeg;
  mj.width = 64;
  mj.height = 48;
  mj.data = encoded.data();
  mj.size = encoded.size();
  ASSERT_TRUE(jpeg.encode(mj, out));
  EXPECT_EQ(out.bytes.data(), encoded.data());
  // ... and corrupt MJPEG data is an encode error once it must be decoded.
  std::vector<uint8_t> broken(encoded.begin(), encoded.begin() + encoded.size() / 3);
  mj.data = broken.data();
  mj.size = broken.size();
  FrameEncoder raw_from_jpeg(OutputFormat::raw_rgb8, 80, 64, 48);
  EXPECT_FALSE(raw_from_jpeg.encode(mj, out));

  // A grey YUYV frame becomes a grey image.
  std::vector<uint8_t> yuyv(64 * 48 * 2);
  for (size_t i = 0; i < yuyv.size(); i += 2) {
    yuyv[i] = 126;
    yuyv[i + 1] = 128;
  }
  Frame y;
  y.format = PixelFormat::yuyv;
  y.width = 64;
  y.height = 48;
  y.data = yuyv.data();
  y.size = yuyv.size();
  ASSERT_TRUE(raw.encode(y, out));
  EXPECT_NEAR(out.bytes[0], 128, 2);
  EXPECT_NEAR(out.bytes[1], 128, 2);
  y.size = 10;  // short frame
  EXPECT_FALSE(raw.encode(y, out));
}

}  // namespace
